#include "core/risk/sample_losses.h"

namespace drcmpc {

void sampleLosses(const Eigen::Vector2d& p, const Eigen::Vector2d& base, const Eigen::MatrixXd& Y,
                  double d_safe, Eigen::Ref<Eigen::VectorXd> c) {
  for (Eigen::Index j = 0; j < Y.rows(); ++j)
    c[j] = d_safe - (p - base - Y.row(j).transpose()).squaredNorm();
}

void sampleLossGradients(const Eigen::Vector2d& p, const Eigen::Vector2d& base,
                         const Eigen::MatrixXd& Y, Eigen::Ref<Eigen::MatrixXd> gradient) {
  for (Eigen::Index j = 0; j < Y.rows(); ++j)
    gradient.row(j) = -2.0 * (p - base - Y.row(j).transpose()).transpose();
}

}  // namespace drcmpc
