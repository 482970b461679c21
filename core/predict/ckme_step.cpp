#include "core/predict/ckme_step.h"

#include <stdexcept>

namespace drcmpc {

CkmeStep::CkmeStep(const CkmeStepData& d, double lambda)
    : contexts_(d.Z),
      outputs_(d.P),
      kernel_(d.input_length_scale),
      output_length_scale_(d.output_length_scale) {
  const Eigen::Index m = contexts_.rows();
  Eigen::MatrixXd A = kernel_.gram(contexts_);
  A.diagonal().array() += static_cast<double>(m) * lambda;
  Eigen::LLT<Eigen::MatrixXd> llt(A);
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("steps[" + std::to_string(d.i - 1) +
                                "]: K_Z + N_s lambda I is not positive definite");
  weight_map_ = llt.solve(Eigen::MatrixXd::Identity(m, m));
  mean_map_ = weight_map_ * outputs_;
}

Eigen::VectorXd CkmeStep::beta(const Eigen::Ref<const Eigen::VectorXd>& z) const {
  Eigen::VectorXd k;
  kernelVector(z, k);
  return weight_map_ * k;
}

Eigen::Vector2d CkmeStep::meanOutput(const Eigen::Ref<const Eigen::VectorXd>& z) const {
  Eigen::VectorXd k;
  kernelVector(z, k);
  return mean_map_.transpose() * k;
}

}  // namespace drcmpc
