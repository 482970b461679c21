#pragma once
// The loss of the collision constraint at each CKME sample of one step, for a planned ego
// position p (one expression wherever a DR set or its certificate needs it):
//
//   c_j(p) = d_safe - ||p - base - Y_j||^2,   dc_j/dp = -2 (p - base - Y_j)^T,   d2c_j/dp2 = -2 I
//
// with the samples' outputs Y (m x 2, relative to the step's base point `base`) and d_safe the
// squared safety distance [m^2]. The lifted rows keep d_safe in their bounds and pass 0.
#include <Eigen/Dense>

namespace drcmpc {

// c (m entries).
void sampleLosses(const Eigen::Vector2d& p, const Eigen::Vector2d& base, const Eigen::MatrixXd& Y,
                  double d_safe, Eigen::Ref<Eigen::VectorXd> c);
// dc/dp (m x 2), row j the gradient of c_j.
void sampleLossGradients(const Eigen::Vector2d& p, const Eigen::Vector2d& base,
                         const Eigen::MatrixXd& Y, Eigen::Ref<Eigen::MatrixXd> gradient);

}  // namespace drcmpc
