#include "core/predict/rbf_kernel.h"

#include <algorithm>
#include <vector>

namespace drcmpc {

Eigen::MatrixXd RbfKernel::gram(const Eigen::MatrixXd& X) const {
  const Eigen::Index m = X.rows();
  Eigen::MatrixXd K(m, m);
  for (Eigen::Index i = 0; i < m; ++i) {
    K(i, i) = 1.0;
    for (Eigen::Index j = 0; j < i; ++j) K(i, j) = K(j, i) = (*this)(X.row(i), X.row(j));
  }
  return K;
}

void RbfKernel::vector(const Eigen::MatrixXd& Z, const Eigen::Ref<const Eigen::VectorXd>& z,
                       Eigen::VectorXd& k) const {
  const double s = -1.0 / (2.0 * l_ * l_);
  k.resize(Z.rows());
  for (Eigen::Index j = 0; j < Z.rows(); ++j)
    k[j] = std::exp(s * (Z.row(j).transpose() - z).squaredNorm());
}

void RbfKernel::jacobian(const Eigen::MatrixXd& Z, const Eigen::Ref<const Eigen::VectorXd>& z,
                         const Eigen::VectorXd& k, Eigen::MatrixXd& G) const {
  const double inv_l2 = 1.0 / (l_ * l_);
  G.resize(Z.rows(), Z.cols());
  for (Eigen::Index j = 0; j < Z.rows(); ++j)
    G.row(j) = (-k[j] * inv_l2) * (z.transpose() - Z.row(j));
}

void RbfKernel::weightedHessian(const Eigen::MatrixXd& Z,
                                const Eigen::Ref<const Eigen::VectorXd>& z,
                                const Eigen::VectorXd& k,
                                const Eigen::Ref<const Eigen::VectorXd>& c,
                                Eigen::MatrixXd& H) const {
  const double inv_l2 = 1.0 / (l_ * l_);
  const Eigen::Index d = Z.cols();
  H.setZero(d, d);
  double diag = 0.0;
  Eigen::VectorXd diff(d);
  for (Eigen::Index j = 0; j < Z.rows(); ++j) {
    const double a = c[j] * k[j];
    if (a == 0.0) continue;
    diff = z - Z.row(j).transpose();
    H.noalias() += (a * inv_l2 * inv_l2) * diff * diff.transpose();
    diag += a;
  }
  H.diagonal().array() -= diag * inv_l2;
}

double medianHeuristicLengthScale(const Eigen::MatrixXd& X) {
  std::vector<double> d2;
  d2.reserve(static_cast<size_t>(X.rows() * (X.rows() - 1) / 2));
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (Eigen::Index j = 0; j < i; ++j) d2.push_back((X.row(i) - X.row(j)).squaredNorm());
  if (d2.empty()) return 1.0;
  auto mid = d2.begin() + static_cast<std::ptrdiff_t>(d2.size() / 2);
  std::nth_element(d2.begin(), mid, d2.end());
  double med = *mid;
  if (d2.size() % 2 == 0) med = 0.5 * (med + *std::max_element(d2.begin(), mid));
  return med > 0.0 ? std::sqrt(0.5 * med) : 1.0;
}

}  // namespace drcmpc
