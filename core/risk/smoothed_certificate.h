#pragma once
// A smooth, conservative version of the certified DR-CVaR bound (core/risk/certified_bound.h),
// made to be one NLP constraint row per step and obstacle (the "condensed" DRCMPC formulation).
//
// The exact bound, for sample losses c in R^m and b = Phi^T beta in R^r, is the value of
//
//   B(c, b) = min over y = (t, g0, w, s) of  F0(y; b) = -t + (g0 + b^T w + eps s) / alpha
//             s.t. sa_j = g0 + Phi_j w - t - c_j >= 0,  se_j = g0 + Phi_j w >= 0   (j = 1..m),
//                  s >= ||w||.
//
// B is convex and piecewise smooth in c, with kinks where the active set changes. Here, at a fixed
// barrier parameter mu,
//
//   y_mu(c, b) = argmin  F0(y; b) - mu [ sum_j log sa_j + sum_j log se_j + log(s^2 - ||w||^2) ],
//   G(c, b)    = F0(y_mu(c, b); b).
//
// Bound: y_mu is feasible, so G >= B. It lies on the central path of a barrier with parameter
// nu = 2m + 2 (one per linear row, two for the second-order cone), where the duality gap is
// exactly nu mu, so B <= G <= B + nu mu. We choose mu = gap / nu: the excess over the exact bound
// is at most `gap` [m^2] whatever m is. G is analytic in (c, b) wherever the MMD ball contains a
// distribution in its interior (otherwise the barrier problem is unbounded below and so is B).
//
// Derivatives, by implicit differentiation of the stationarity condition
// F(y, c, b) = f(b) + mu grad Psi(y, c) = 0 (f = grad_y F0, constant in y; Psi the barrier), with
// H = mu grad^2 Psi and v = H^{-1} f:
//
//   dG/dc_j = mu (a1_j . v) / sa_j^2                 (a1_j = grad_y sa_j)
//   dG/db   = (w - v_w) / alpha
//   d2G     = J^T f_theta + f_theta^T J + 2 mu sum_k (a_k . v) / s_k^3 D_k D_k^T - mu J^T T_v J
//
// with J = dy/dtheta, f_theta = df/dtheta, D_k = J^T a_k - d(offset of row k)/dtheta, and T_v the
// cone barrier's third derivative contracted with v. This is the exact Hessian (no
// approximation); it needs only closed-form derivatives of the logarithms. chain() applies it
// through a parametrisation theta(x) of the plan, so the caller gets gradients and Hessians in
// the plan variables directly.
//
// Numerics. Newton's method runs on z = (t, Q^T (g0, w), s), where the first columns of the
// orthogonal Q span the row space of [1 Phi] (core/risk/barrier_core.h, with the cone's step
// limit and centre, the exact line search and the unboundedness test shared with
// certified_bound.cpp, and the same names sa, se, s, cone_slack): when the constant
// function lies in the span of Phi (always so when Phi is square), a direction of (g0, w) leaves
// every row unchanged and is curved only by the cone; in z it never mixes with the ~1/s^2
// curvature of the nearly active rows. Solves are warm-started from the previous solution (a
// planner evaluates nearby points): lowering t makes every row feasible again, since t only
// enters sa with a negative sign. A cold solve follows the central path from mu = 1.
#include <Eigen/Dense>
#include <memory>

#include "core/risk/barrier_core.h"
#include "core/risk/certified_bound.h"

namespace drcmpc {

class SmoothedCertificate {
 public:
  using Vec = Eigen::VectorXd;
  using Mat = Eigen::MatrixXd;

  // Features Phi (m x r, full column rank). Resets the warm start when the size changes.
  void setFeatures(const Mat& phi);
  // Radius eps > 0 (the cone needs it), level alpha in (0, 1), gap > 0 [m^2]: mu = gap / nu.
  // Throws std::invalid_argument on invalid values.
  void setParameters(double epsilon, double alpha, double gap);
  double mu() const { return mu_; }
  double gap() const { return gap_; }
  double epsilon() const { return eps_; }
  double alpha() const { return alpha_; }
  int samples() const { return m_; }
  int rank() const { return r_; }

  // Solves the barrier problem at (c, b), warm from the last solution if there is one. Returns
  // false when no minimiser was found (the ball holds no distribution: the problem is unbounded
  // below; or Newton's method stalled): value() is then not a bound.
  bool solve(const Vec& c, const Vec& b);
  double value() const { return value_; }
  int newtonSteps() const { return steps_; }
  void resetWarmStart() { has_solution_ = false; }
  // Solves that found no minimiser since the last call: each is a row the outer solver could not
  // evaluate (an evaluation error, PlanAttempt::evaluation_errors).
  int takeFailedSolves() {
    const int n = failed_solves_;
    failed_solves_ = 0;
    return n;
  }
  // The same, counted over every certificate of the process (for benchmarks).
  static long failedSolvesInProcess();
  // chain() calls whose curvature overflowed and was dropped (a zero Hessian block).
  int sanitisedHessians() const { return sanitised_hessians_; }

  // After a successful solve: the minimiser's certificate (t, g0, w) and dG/dc, dG/db.
  double t() const { return z_(0) - shift_; }
  double g0() const;
  Vec w() const;
  const Vec& gradientC() const { return gc_; }
  const Vec& gradientB() const { return gb_; }

  // Chain rule through theta(x): Cx = dc/dx (m x nx), Bx = db/dx (r x nx). Writes the gradient
  // dG/dx and the curvature through theta's first derivatives, Theta_x^T (d2G/dtheta2) Theta_x;
  // the caller adds gradientC() . d2c/dx2 + gradientB() . d2b/dx2. A curvature that overflows
  // (a nearly singular Newton matrix) is written as zero, never as NaN.
  void chain(const Mat& Cx, const Mat& Bx, Vec& grad, Mat& hess);

 private:
  // Slacks at z into sa_, se_, cone_slack_; false unless strictly feasible.
  bool slacks(const Vec& z);
  // Gradient and Hessian of phi / mu = f^T z / mu + Psi(z) at z_ (slacks current).
  void newtonSystem(double mu);
  // Damped Newton at fixed mu until the decrement is below `decrement`; false on stall.
  bool centre(double mu, double decrement, int max_steps);
  // The step length along dz_ that minimises phi / mu (strictly inside the domain).
  double lineSearch(double mu);
  bool coldStart();
  bool pathFollowing();
  bool fromExactSolver();
  bool provesUnbounded() const;
  void derivatives();

  int m_ = 0, r_ = 0, k_ = 0, n_ = 0;
  RowSpaceBasis basis_;  // of [1 Phi]
  double eps_ = 0, alpha_ = 0.1, gap_ = 1e-3, mu_ = 0;
  double shift_ = 0;  // the inner problem is solved at c - shift_ (shift_ = max_j c_j)
  Mat kmat_;          // [1 Phi] Q restricted to the row space, m x k
  Mat phi_;
  Eigen::LDLT<Mat> phi_gram_;  // of Phi^T Phi (full rank)
  Vec b_;
  std::unique_ptr<CertifiedBoundSolver> exact_;  // cold starts
  CertifiedBoundInput exact_in_;
  CertifiedBoundResult exact_out_;
  Mat wmap_;  // w = wmap_ * ytilde, r x (r+1)
  Vec z0_;    // g0 = z0_ . ytilde
  Vec c_, fgw_, f_;
  Vec z_, z_try_, sa_, se_, sa_try_, se_try_;
  double cone_slack_ = 1, cone_slack_try_ = 1;
  Vec grad_, dz_, dsa_, dse_, tmp_m_;
  Mat hess_, kd_;
  Eigen::LDLT<Mat> ldlt_;  // of diag(scale_) grad^2 Psi diag(scale_)
  Vec scale_;
  bool factored_ = false;
  // grad^2 Psi^{-1} rhs from the scaled factorisation.
  template <typename Rhs>
  Mat newtonSolve(const Rhs& rhs) const {
    return scale_.asDiagonal() * ldlt_.solve(scale_.asDiagonal() * rhs);
  }
  bool has_solution_ = false;
  bool unbounded_ = false;  // the last solve proved B = -inf
  double value_ = 0;
  int steps_ = 0;
  int failed_solves_ = 0;
  int sanitised_hessians_ = 0;
  // Derivative data at the solution.
  Vec gc_, gb_, vp_, a1v_, a2v_, qmv_, gq_;
  Mat rhs_, jx_, fx_, d1_, d2_;
};

}  // namespace drcmpc
