#include "core/risk/embedding_features.h"

#include <algorithm>

namespace drcmpc {

Eigen::MatrixXd embeddingFeatures(const Eigen::MatrixXd& K, const EmbeddingFeatureOptions& opt) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(K);
  const Eigen::VectorXd& s = es.eigenvalues();  // ascending
  const Eigen::Index m = K.rows();
  const double s_max = s[m - 1];
  Eigen::Index r = 0;
  while (r < m && r < opt.max_rank && s[m - 1 - r] >= opt.rel_tol * s_max) ++r;
  r = std::max<Eigen::Index>(r, 1);
  Eigen::MatrixXd phi(m, r);
  for (Eigen::Index k = 0; k < r; ++k)
    phi.col(k) = es.eigenvectors().col(m - 1 - k) * std::sqrt(std::max(s[m - 1 - k], 0.0));
  return phi;
}

}  // namespace drcmpc
