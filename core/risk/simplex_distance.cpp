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

Eigen::VectorXd nearestInMmd(const Eigen::MatrixXd& phi, const Eigen::VectorXd& target,
                             const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& project,
                             int max_iterations, double tolerance, int* iterations) {
  // Lipschitz constant of the gradient Phi Phi^T (w - target): the largest eigenvalue of
  // Phi^T Phi (r x r, small).
  const Eigen::MatrixXd G = phi.transpose() * phi;
  const double L =
      std::max(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(G).eigenvalues().maxCoeff(), 1e-12);
  Eigen::VectorXd w = project(target), y = w, prev = w;
  double theta = 1.0;
  int it = 0;
  while (it < max_iterations) {
    ++it;
    const Eigen::VectorXd grad = phi * (phi.transpose() * (y - target));
    prev = w;
    w = project(y - grad / L);
    const double theta_next = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * theta * theta));
    y = w + ((theta - 1.0) / theta_next) * (w - prev);
    theta = theta_next;
    if ((w - prev).lpNorm<Eigen::Infinity>() < tolerance) break;
  }
  if (iterations) *iterations = it;
  return w;
}

SimplexDistance mmdDistanceToSimplex(const Eigen::MatrixXd& phi, const Eigen::VectorXd& beta,
                                     int max_iterations, double tolerance) {
  SimplexDistance out;
  out.mu = nearestInMmd(phi, beta, projectOntoSimplex, max_iterations, tolerance, &out.iterations);
  out.distance = (phi.transpose() * (out.mu - beta)).norm();
  return out;
}

}  // namespace drcmpc
