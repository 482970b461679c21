#include "core/risk/sample_losses.h"

namespace drcmpc {

void sampleLosses(const Eigen::Vector2d& p, const Eigen::Vector2d& base, const Eigen::MatrixXd& Y,
                  double d_safe, Eigen::Ref<Eigen::VectorXd> c, Eigen::MatrixXd* gradient) {
  const Eigen::Index m = Y.rows();
  if (gradient) gradient->resize(m, 2);
  for (Eigen::Index j = 0; j < m; ++j) {
    const Eigen::Vector2d r = p - base - Y.row(j).transpose();
    c[j] = d_safe - r.squaredNorm();
    if (gradient) gradient->row(j) = -2.0 * r.transpose();
  }
}

}  // namespace drcmpc
