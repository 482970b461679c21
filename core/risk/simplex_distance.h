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
#include <functional>

namespace drcmpc {

// Euclidean projection of v onto the probability simplex.
Eigen::VectorXd projectOntoSimplex(const Eigen::VectorXd& v);

// The nearest point to `target` in the MMD geometry over a closed convex set C given by its
// Euclidean projection: min over w in C of 0.5 ||Phi^T (w - target)||^2, by accelerated projected
// gradient (FISTA) from project(target), until an iterate moves by less than `tolerance` (max
// norm) or after max_iterations. Returns a point of C (the last iterate); *iterations, if given,
// the steps taken. Shared by the distance to the simplex and the saturation radius.
Eigen::VectorXd nearestInMmd(const Eigen::MatrixXd& phi, const Eigen::VectorXd& target,
                             const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& project,
                             int max_iterations, double tolerance, int* iterations = nullptr);

struct SimplexDistance {
  double distance = 0.0;  // ||Phi^T (mu - beta)|| at mu
  Eigen::VectorXd mu;     // the nearest distribution found
  int iterations = 0;
};

SimplexDistance mmdDistanceToSimplex(const Eigen::MatrixXd& phi, const Eigen::VectorXd& beta,
                                     int max_iterations = 500, double tolerance = 1e-10);

}  // namespace drcmpc
