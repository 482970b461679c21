#include "core/predict/ckme_step.h"

#include <stdexcept>

namespace drcmpc {

CkmeStep::CkmeStep(const CkmeStepData& d, double lambda)
    : Z_(d.Z), P_(d.P), kernel_(d.input_length_scale), output_length_scale_(d.output_length_scale) {
  const Eigen::Index m = Z_.rows();
  Eigen::MatrixXd A = kernel_.gram(Z_);
  A.diagonal().array() += static_cast<double>(m) * lambda;
  Eigen::LLT<Eigen::MatrixXd> llt(A);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("steps[" + std::to_string(d.i - 1) +
                                "]: K_Z + N_s lambda I is not positive definite");
  A_inv_ = llt.solve(Eigen::MatrixXd::Identity(m, m));
  W_ = A_inv_ * P_;
}

Eigen::VectorXd CkmeStep::beta(const Eigen::Ref<const Eigen::VectorXd>& z) const {
  Eigen::VectorXd k;
  kernelVector(z, k);
  return A_inv_ * k;
}

Eigen::Vector2d CkmeStep::meanOutput(const Eigen::Ref<const Eigen::VectorXd>& z) const {
  Eigen::VectorXd k;
  kernelVector(z, k);
  return W_.transpose() * k;
}

}  // namespace drcmpc
