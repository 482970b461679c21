#include "core/risk/simplex_distance.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace drcmpc {

Eigen::VectorXd projectOntoSimplex(const Eigen::VectorXd& v) {
  // Sort-based projection: find the threshold tau with sum_j max(v_j - tau, 0) = 1.
  std::vector<double> s(v.data(), v.data() + v.size());
  std::sort(s.begin(), s.end(), std::greater<double>());
  double cum = 0.0, tau = 0.0;
  for (size_t k = 0; k < s.size(); ++k) {
    cum += s[k];
    const double t = (cum - 1.0) / static_cast<double>(k + 1);
    if (k + 1 == s.size() || s[k + 1] <= t) {
      tau = t;
      break;
    }
  }
  return (v.array() - tau).max(0.0).matrix();
}

SimplexDistance mmdDistanceToSimplex(const Eigen::MatrixXd& phi, const Eigen::VectorXd& beta,
                                     int max_iterations, double tolerance) {
  SimplexDistance out;
  // Lipschitz constant of the gradient Phi Phi^T (mu - beta): the largest eigenvalue of
  // Phi^T Phi (r x r, small).
  const Eigen::MatrixXd G = phi.transpose() * phi;
  const double L =
      std::max(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(G).eigenvalues().maxCoeff(), 1e-12);
  Eigen::VectorXd mu = projectOntoSimplex(beta), y = mu, prev = mu;
  double theta = 1.0;
  for (int it = 0; it < max_iterations; ++it) {
    out.iterations = it + 1;
    const Eigen::VectorXd grad = phi * (phi.transpose() * (y - beta));
    prev = mu;
    mu = projectOntoSimplex(y - grad / L);
    const double theta_next = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * theta * theta));
    y = mu + ((theta - 1.0) / theta_next) * (mu - prev);
    theta = theta_next;
    if ((mu - prev).lpNorm<Eigen::Infinity>() < tolerance) break;
  }
  out.mu = mu;
  out.distance = (phi.transpose() * (mu - beta)).norm();
  return out;
}

}  // namespace drcmpc
