#pragma once
// The worst-case CVaR over an MMD ball of distributions on a finite support, computed from its
// definition (docs/problem.md section 5.1, docs/testing.md), independently of the planner's
// certificate solvers (no barrier, no smoothing, no features):
//
//   W = max over p, q of  q^T l
//       subject to  p in the probability simplex on the m support points,
//                   (p - c)^T K (p - c) <= eps^2           (the MMD ball, K the full Gram matrix),
//                   0 <= q <= p / alpha,  sum q = 1        (q^T l is then CVaR_alpha^p(l) at best).
//
// Method: Lagrangian relaxation of the ball. For a multiplier lambda > 0 the relaxed problem,
// over q in the simplex and r = p - alpha q in (1 - alpha) times the simplex, is a concave
// quadratic programme; an accelerated projected gradient (own Euclidean projection onto the
// simplex) solves it. Its value plus its Frank-Wolfe gap plus lambda eps^2 bounds W from above
// (weak duality). A bisection on lambda brackets the ball's boundary; the segment between the
// bracket's infeasible and feasible maximisers crosses the ball's boundary, and the crossing point
// (a feasible distribution) gives W's lower bound as its exact CVaR (by sorting). The lower bound
// is the primal value the oracle reports and relies on: it is attained by a distribution that lies
// in the ball, so it can only understate the true worst case.
#include <Eigen/Dense>

namespace drcmpc::oracle {

// CVaR_alpha of the discrete distribution p on the losses l: the mean of the worst alpha-tail,
// by sorting (the definition; p need not be normalised exactly, it is used as given).
double discreteCvar(const Eigen::VectorXd& l, const Eigen::VectorXd& p, double alpha);

// The Euclidean projection of v onto {x >= 0, sum x = total} (sort-based).
Eigen::VectorXd projectOntoScaledSimplex(const Eigen::VectorXd& v, double total = 1.0);

struct WorstCaseInput {
  Eigen::VectorXd l;  // [m^2] losses at the support points
  Eigen::VectorXd c;  // [-] the ball's centre: weights on the support points (any sign)
  Eigen::MatrixXd K;  // [-] the output kernel's Gram matrix over the support points (m x m)
  double epsilon = 0.1;
  double alpha = 0.1;
};

struct WorstCaseResult {
  // [m^2] CVaR of the best distribution found in the ball (-inf: none was found, e.g. a ball
  // around a signed centre that holds no distribution).
  double lower = 0.0;
  // [m^2] a dual bound: W <= upper (max_j l_j at most).
  double upper = 0.0;
  Eigen::VectorXd p;         // the distribution that attains `lower` (empty when none)
  double distance = 0.0;     // its MMD distance to the centre, <= epsilon
  int inner_iterations = 0;  // projected-gradient iterations, all multipliers
};

WorstCaseResult worstCaseCvar(const WorstCaseInput& in);

}  // namespace drcmpc::oracle
