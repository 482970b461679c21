#pragma once
// One fitted CKME operator G_i (paper eq:empirical_ckme_def, eq:contextual_prediction2):
//
//   beta(z) = (K_Z + N_s lambda I)^{-1} k(z),      k_j(z) = exp(-||z - Z_j||^2 / (2 l_in^2))
//   y(z)    = sum_j beta_j(z) P_j = W^T k(z),      W = (K_Z + N_s lambda I)^{-1} P
//
// Factorised once at construction, so evaluation is O(N_s d) per query with no solves. Exact
// first and second derivatives in z are provided because z is made of the OCP's decision
// variables (the ego's planned positions).
#include <Eigen/Dense>

#include "core/predict/ckme_model.h"
#include "core/predict/rbf_kernel.h"

namespace drcmpc {

class CkmeStep {
 public:
  CkmeStep(const CkmeStepData& data, double lambda);

  int samples() const { return static_cast<int>(contexts_.rows()); }
  int contextDim() const { return static_cast<int>(contexts_.cols()); }
  const Eigen::MatrixXd& contexts() const { return contexts_; }
  const Eigen::MatrixXd& outputs() const { return outputs_; }
  const RbfKernel& inputKernel() const { return kernel_; }
  double outputLengthScale() const { return output_length_scale_; }
  // (K_Z + N_s lambda I)^{-1}: maps k(z) to beta(z).
  const Eigen::MatrixXd& weightMap() const { return weight_map_; }
  // W = (K_Z + N_s lambda I)^{-1} P: maps k(z) to the mean output.
  const Eigen::MatrixXd& meanMap() const { return mean_map_; }

  void kernelVector(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::VectorXd& k) const {
    kernel_.vector(contexts_, z, k);
  }
  Eigen::VectorXd beta(const Eigen::Ref<const Eigen::VectorXd>& z) const;
  Eigen::Vector2d meanOutput(const Eigen::Ref<const Eigen::VectorXd>& z) const;

 private:
  Eigen::MatrixXd contexts_, outputs_, weight_map_, mean_map_;
  RbfKernel kernel_;
  double output_length_scale_;
};

}  // namespace drcmpc
