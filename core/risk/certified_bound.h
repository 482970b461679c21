#pragma once
// Certified bound of the distributionally robust CVaR collision constraint (MMD-DRO
// reformulation of Nemmour et al. / Zhu et al.) for one obstacle at one step.
//
// Data: m sample losses c in R^m, nominal embedding weights beta in R^m (any sign, usually
// summing to 1), features Phi in R^{m x r} (the RKHS function f has values f_j = Phi_j w at the
// samples and norm ||f||_H = ||w||_2), MMD radius epsilon >= 0 and CVaR level alpha in (0,1):
//
//   B = min over (t in R, g0 in R, w in R^r) of  -t + (g0 + beta^T Phi w + epsilon ||w||_2) / alpha
//       subject to  g0 + Phi_j w >= c_j + t  and  g0 + Phi_j w >= 0   for j = 1..m.
//
// Its Lagrangian dual is
//
//   B = max over mu in simplex(m) with ||Phi^T (mu - beta)||_2 <= epsilon of CVaR_alpha^mu(c),
//   CVaR_alpha^mu(c) = min_t [ -t + (1/alpha) sum_j mu_j (c_j + t)_+ ],
//
// the worst alpha-tail mean of the loss over every distribution on the samples within the MMD
// ball. Hence B <= 0 certifies the distributionally robust constraint. Any feasible (t, g0, w)
// whose objective is <= 0 is itself such a certificate, so the solver reports the objective of
// the feasible point it returns: an upper bound on B, within `gap` of it. When the ball holds no
// probability vector the dual is empty and the primal is unbounded below: B = -inf, and the
// constraint is vacuous rather than satisfied in any useful sense.
//
// The solver is an exact interior-point method (log barrier of the second-order cone program
// with s >= ||w||, primal-dual Newton metric, exact line search), not a smoothing or sampling
// approximation. Convergence is declared by weak duality: the returned mu lies in the simplex
// and (to rounding) the ball, and bound - CVaR^mu(c) <= tolerance.
#include <Eigen/Dense>
#include <memory>

namespace drcmpc {

struct CertifiedBoundInput {
  Eigen::VectorXd c;     // [m^2] losses c_j = d_safe - ||p - p_hat_j||^2 at the sample points
  Eigen::VectorXd beta;  // [-] nominal embedding weights
  Eigen::MatrixXd phi;   // [-] m x r features: f_j = phi.row(j) * w, ||f||_H = ||w||
  double epsilon = 0.1;  // [-] MMD radius
  double alpha = 0.1;    // [-] CVaR level in (0,1)
};

struct CertifiedBoundResult {
  double bound = 0;     // [m^2] objective at the returned feasible point (>= B); -inf if unbounded
  bool bounded = true;  // false: the MMD ball holds no probability distribution (vacuous)
  bool converged = false;  // gap <= tolerance (or unboundedness proved)
  int iterations = 0;      // Newton steps taken
  double t = 0, g0 = 0;    // [m^2] minimiser
  Eigen::VectorXd w;       // [m^2] minimiser
  // [m^2] bound - B <= gap: bound - CVaR^mu(c) for the returned mu (weak duality), plus
  // (||Phi^T (mu - beta)|| - epsilon)_+ ||w|| / alpha for a mu pushed out of the ball by rounding.
  // Meaningful even when not converged; infinite only if no certificate could be formed.
  double gap = 0;
  // [-] a worst-case distribution (dual solution, a probability vector) from the barrier
  // multipliers; it certifies `gap`. Empty when unbounded.
  Eigen::VectorXd mu;
  // [-] d bound / d c_j: the multipliers of g0 + Phi_j w >= c_j + t (>= 0, summing to 1), the
  // derivative a planner needs to push the plan away from the samples. Empty when unbounded.
  Eigen::VectorXd dbound_dc;
};

// Throws std::invalid_argument on inconsistent sizes, alpha outside (0,1), epsilon < 0,
// non-finite data or a non-positive tolerance. `tolerance` is the absolute accuracy [m^2].
CertifiedBoundResult certifiedBound(const CertifiedBoundInput& in, double tolerance = 1e-10);

// Same computation, keeping its buffers between calls: repeated solves of one problem size
// (the planner's case: every step and obstacle has the same m and r) do not allocate.
class CertifiedBoundSolver {
 public:
  CertifiedBoundSolver();
  ~CertifiedBoundSolver();
  CertifiedBoundSolver(CertifiedBoundSolver&&) noexcept;
  CertifiedBoundSolver& operator=(CertifiedBoundSolver&&) noexcept;

  void solve(const CertifiedBoundInput& in, double tolerance, CertifiedBoundResult& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// CVaR_alpha of the discrete distribution with probabilities mu (mu >= 0, sum 1) on values c:
// the mean of the worst alpha-tail. Throws std::invalid_argument on size mismatch, alpha outside
// (0,1), or mu not a probability vector to 1e-8.
double discreteCvar(const Eigen::VectorXd& c, const Eigen::VectorXd& mu, double alpha);

}  // namespace drcmpc
