#pragma once
// MMD distance from a signed nominal embedding to the nearest probability distribution on the
// same samples:
//
//   d(beta) = min over mu in simplex(m) of || Phi^T (mu - beta) ||_2
//
// (with K_X ~ Phi Phi^T, ||Phi^T v|| is the RKHS norm of sum_j v_j k(y_j, .)). The CKME weights
// beta are not a probability vector (entries of either sign), so the MMD ball of radius eps
// around the CKME embedding holds no distribution whenever eps < d(beta), and the DR-CVaR
// constraint is then vacuous. The planner widens the radius to eps + d (docs/design.md).
//
// Solved by accelerated projected gradient (FISTA) on 0.5 ||Phi^T (mu - beta)||^2; the returned
// distance is evaluated at the returned feasible mu, so it is an upper bound of d(beta): the
// widened ball is guaranteed to hold that mu.
#include <Eigen/Dense>

namespace drcmpc {

// Euclidean projection of v onto the probability simplex.
Eigen::VectorXd projectOntoSimplex(const Eigen::VectorXd& v);

struct SimplexDistance {
  double distance = 0.0;  // ||Phi^T (mu - beta)|| at mu
  Eigen::VectorXd mu;     // the nearest distribution found
  int iterations = 0;
};

SimplexDistance mmdDistanceToSimplex(const Eigen::MatrixXd& phi, const Eigen::VectorXd& beta,
                                     int max_iterations = 500, double tolerance = 1e-10);

}  // namespace drcmpc
