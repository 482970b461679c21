#include "core/risk/certified_bound.h"

#include "core/risk/barrier_core.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace drcmpc {
namespace {

// Barrier schedule: tau grows by kTauGrowth once the Newton decrement is below
// kCentredDecrement; at the final tau the duality certificate is tried once the decrement is
// below kFinalDecrement.
constexpr double kTauGrowth = 20.0;
constexpr double kCentredDecrement = 1.0;
constexpr double kFinalDecrement = 0.1;
// The primal-dual metric stays within this factor of the barrier Hessian, row by row.
constexpr double kMetricSafeguard = 1e4;
// A step may not take a slack below this fraction of the value its multiplier asks for.
constexpr double kNeighbourhood = 0.01;
// Typical solves take 15-40 steps (m = 9 to 257); the cap only stops a stalled solve.
constexpr int kMaxNewtonSteps = 300;
// The exact line search stops once its own Newton decrement is below this.
constexpr double kLineSearchDecrement = 1e-6;
// Dual steps stop short of the boundary by this fraction so the multipliers stay positive.
constexpr double kStepFraction = 0.99;
constexpr int kMaxBacktracks = 60;

using S = double;

struct Outcome {
  using Vec = Eigen::VectorXd;
  S bound = 0;
  S gap = 0;
  bool bounded = true;
  bool converged = false;
  int iterations = 0;
  S t = 0, g0 = 0;
  Vec w, mu, dbound_dc;
};

// Path following on the log barrier of the SOCP in (t, g0, w, s), s >= ||w||:
//
//   F_tau = tau (-t + (g0 + beta^T Phi w + eps s) / alpha)
//           - sum_j log(sa_j) - sum_j log(se_j) - log(s^2 - ||w||^2),
//   sa_j = g0 + Phi_j w - t - c_j,  se_j = g0 + Phi_j w,
//
// whose minimiser is within nu / tau = (2m + 2) / tau of B.
//
// Newton steps use the primal-dual metric of the linear rows (each row's 1/slack^2 replaced by
// tau y / slack, with multipliers y updated by the primal-dual linearisation of
// slack * y = 1/tau): after tau grows, that metric moves the nearly active slacks to their new
// central values in one step, where the barrier Hessian overshoots and forces many short steps.
// The step length exactly minimises F_tau along the direction within a neighbourhood of the
// path, so F_tau decreases monotonically and the iterate stays strictly feasible: its objective
// is always an upper bound on B. After each step s, which only the objective and the cone see,
// is set to its exact minimiser s = (1 + R) / k, k = tau eps / alpha, R = sqrt(1 + k^2 ||w||^2):
// otherwise a long step can leave the iterate hugging the cone's boundary, from where Newton
// steps crawl.
//
// Termination is by weak duality, so it does not rely on how the iterate was found: the
// multipliers of a barrier Newton step at the final tau give a mu in the simplex and (to
// rounding) the MMD ball, and f(x) - CVaR^mu(c) bounds f(x) - B.
//
// Newton's method works on y = Q^T (g0, w), where the first k columns of the orthogonal Q span the
// row space of G = [1 Phi]. Directions in the null space of G (there is always one when Phi is
// square: the constant function is then in its span) leave every linear slack unchanged and are
// curved only by the cone barrier. In (g0, w) coordinates the ~1/slack^2 curvature of the nearly
// active rows would swamp that O(1) information by rounding; in y coordinates the null block never
// sees it.
//
// The basis, the cone's step limit and centre, the exact line search and the unboundedness test
// are core/risk/barrier_core.h's, shared with the smoothed certificate.
class BarrierSolver {
 public:
  using Vec = Eigen::VectorXd;
  using Mat = Eigen::MatrixXd;

  void solve(const Vec& c, const Vec& beta, const Mat& phi, S eps, S alpha, S tol, Outcome& out);

 private:
  void setUp(const Vec& c, const Vec& beta, const Mat& phi, S eps, S alpha);
  bool nullSpaceObjectiveVanishes() const;
  // Slacks of (t, g0, w, s) into the given buffers; false unless strictly feasible.
  bool slacks(S t, S g0, const Vec& w, S s, Vec& u, Vec& sa, Vec& se, S& cone) const;
  // Newton matrix with weights wa, we on the a- and e-rows plus the cone barrier's Hessian;
  // factors it and solves for the objective (hf_) and the barrier gradient (hp_).
  void assemble(const Vec& wa, const Vec& we);
  void factorise();
  // Slack changes along d_.
  void mapDirection();
  S maxDualStep(const Vec& dya, const Vec& dye) const;
  S lineSearch(S tau) const;
  // Moves the primal iterate by h d_, halving h if rounding breaks strict feasibility.
  bool takePrimalStep(S h);
  void centreCone(S tau);
  S trueObjective() const;
  bool provesUnbounded() const;
  // Multipliers from the barrier Newton step at tau into out.mu / out.dbound_dc, and the duality
  // gap they certify.
  S certify(S tau, Outcome& out);
  S tailMean(const Vec& mu) const;
  // eps = 0 with G = [1 Phi] of full row rank: the values u = G (g0, w) are free, so B is the CVaR
  // under the unique lambda with G^T lambda = (1, Phi^T beta). Handles (and returns true for) the
  // cases the barrier cannot: some lambda_j <= 0 leaves no strictly feasible dual, so no central
  // path (lambda_j < 0: B = -inf; lambda_j = 0: a free direction of zero cost).
  bool zeroRadiusInClosedForm(Outcome& out);

  const Vec* losses_ = nullptr;
  const Vec* beta_ = nullptr;
  const Mat* phi_ = nullptr;
  int m_ = 0, r_ = 0, k_ = 0, ny_ = 0, n_ = 0;
  bool cone_ = false;
  S eps_ = 0, alpha_ = 0, nu_ = 0, c_min_ = 0, c_scale_ = 0;
  std::vector<int> order_;  // samples by decreasing loss

  RowSpaceBasis basis_;  // G = [1 Phi]: its QR, Q ((r+1) x (r+1)) and kmat = G Q[:, :k]
  const Eigen::ColPivHouseholderQR<Mat>& qr_ = basis_.qr();
  const Mat& q_ = basis_.q();
  const Mat& kmat_ = basis_.kmat();
  Mat kd_;        // diag(.) * kmat_
  Vec b_;         // Phi^T beta
  Vec fgw_, fy_;  // objective on (g0, w) and on y
  Vec fvec_;      // objective on the Newton variables (t, y, [s])
  Vec z_;         // Q^T e_0: g0 in y coordinates

  // Primal iterate and its slacks (cone_slack_ = s^2 - ||w||^2); multipliers of the linear rows.
  S t_ = 0, g0_ = 0, s_ = 1, cone_slack_ = 1;
  Vec w_, u_, sa_, se_, ya_, ye_;
  Vec w_try_, u_try_, sa_try_, se_try_;

  Mat h_, rhs2_;
  Vec diag_;
  Eigen::LDLT<Mat> ldlt_;
  Vec gphi_, hf_, hp_, d_, v_, wa_, we_, tmp_m_, dgw_, du_, dsa_, dse_, dya_, dye_;
  Vec mu_cert_, tmp_r_;
  S p1_ = 0, p2_ = 0;          // cone slack along d_: q(h) = q + 2 p1 h + p2 h^2
  S a_ = 0, bq_ = 0, cq_ = 0;  // Newton decrement: lambda^2 = tau^2 a + 2 tau bq + cq
};

void BarrierSolver::setUp(const Vec& c, const Vec& beta, const Mat& phi, S eps, S alpha) {
  losses_ = &c;
  beta_ = &beta;
  phi_ = &phi;
  m_ = static_cast<int>(phi.rows());
  r_ = static_cast<int>(phi.cols());
  eps_ = eps;
  alpha_ = alpha;
  cone_ = eps > 0;
  c_min_ = c.minCoeff();
  c_scale_ = c.cwiseAbs().maxCoeff();
  order_.resize(static_cast<size_t>(m_));
  std::iota(order_.begin(), order_.end(), 0);
  std::sort(order_.begin(), order_.end(), [&](int i, int j) { return c(i) > c(j); });

  basis_.compute(phi);
  k_ = basis_.rank();

  b_.resize(r_);
  b_.noalias() = phi.transpose() * beta;
  fgw_.resize(r_ + 1);
  fgw_(0) = S(1) / alpha;
  fgw_.tail(r_) = b_ / alpha;
  fy_.resize(r_ + 1);
  fy_.noalias() = q_.transpose() * fgw_;

  // Without the norm (eps = 0) nothing curves the null space; it is dropped (after checking that
  // the objective is flat there). With it, the cone barrier curves every direction.
  ny_ = cone_ ? r_ + 1 : k_;
  n_ = 1 + ny_ + (cone_ ? 1 : 0);
  nu_ = S(2 * m_ + (cone_ ? 2 : 0));

  kd_.resize(m_, k_);
  fvec_.resize(n_);
  fvec_(0) = S(-1);
  fvec_.segment(1, ny_) = fy_.head(ny_);
  if (cone_) fvec_(n_ - 1) = eps / alpha;
  z_ = q_.row(0).head(ny_).transpose();

  w_.resize(r_);
  w_try_.resize(r_);
  tmp_r_.resize(r_);
  for (Vec* v : {&u_, &sa_, &se_, &ya_, &ye_, &u_try_, &sa_try_, &se_try_, &wa_, &we_, &tmp_m_,
                 &du_, &dsa_, &dse_, &dya_, &dye_, &mu_cert_})
    v->setZero(m_);
  h_.resize(n_, n_);
  rhs2_.resize(n_, 2);
  for (Vec* v : {&gphi_, &hf_, &hp_, &d_}) v->setZero(n_);
  v_.setZero(ny_);
  dgw_.setZero(r_ + 1);
}

bool BarrierSolver::nullSpaceObjectiveVanishes() const {
  // Without the norm term, moving (g0, w) along null(G) changes the objective and nothing else.
  return fy_.tail(r_ + 1 - k_).norm() <= S(1e-10) * fy_.norm();
}

bool BarrierSolver::slacks(S t, S g0, const Vec& w, S s, Vec& u, Vec& sa, Vec& se, S& cone) const {
  u.noalias() = (*phi_) * w;
  u.array() += g0;
  sa = u - *losses_;
  sa.array() -= t;
  se = u;
  if (!((sa.array() > 0).all() && (se.array() > 0).all())) return false;
  if (!cone_) return true;
  const S nw = w.norm();
  if (!(s > nw)) return false;
  // Factored so that a point close to the cone's boundary keeps its relative accuracy.
  cone = (s - nw) * (s + nw);
  return cone > 0;
}

void BarrierSolver::assemble(const Vec& wa, const Vec& we) {
  h_.setZero();
  gphi_.setZero();
  h_(0, 0) = wa.sum();
  h_.block(1, 0, k_, 1).noalias() = -kmat_.transpose() * wa;
  h_.block(0, 1, 1, k_) = h_.block(1, 0, k_, 1).transpose();
  // K^T diag(wa + we) K as a symmetric rank-m update of the lower triangle (all the
  // factorisation reads): half the flops of the general product.
  tmp_m_ = (wa + we).cwiseSqrt();
  kd_.noalias() = tmp_m_.asDiagonal() * kmat_;
  h_.block(1, 1, k_, k_).template selfadjointView<Eigen::Lower>().rankUpdate(kd_.transpose());
  gphi_(0) = sa_.cwiseInverse().sum();
  tmp_m_ = sa_.cwiseInverse() + se_.cwiseInverse();
  gphi_.segment(1, k_).noalias() = -kmat_.transpose() * tmp_m_;

  if (cone_) {
    // psi = -log(s^2 - ||w||^2) with w = W y, W = Q.bottomRows(r), W^T W = I - z z^T.
    v_.noalias() = q_.bottomRows(r_).transpose() * w_;
    const S iq = S(1) / cone_slack_;
    auto hyy = h_.block(1, 1, ny_, ny_).template selfadjointView<Eigen::Lower>();
    hyy.rankUpdate(v_, S(4) * iq * iq);
    hyy.rankUpdate(z_, -S(2) * iq);
    h_.block(1, 1, ny_, ny_).diagonal().array() += S(2) * iq;
    const int is = n_ - 1;
    h_.block(1, is, ny_, 1) = (-S(4) * s_ * iq * iq) * v_;
    h_.block(is, 1, 1, ny_) = h_.block(1, is, ny_, 1).transpose();
    h_(is, is) = S(2) * (s_ * s_ + w_.squaredNorm()) * iq * iq;
    gphi_.segment(1, ny_) += (S(2) * iq) * v_;
    gphi_(is) = -S(2) * s_ * iq;
  }

  factorise();
  // Solving for the objective and the barrier gradient separately keeps the O(1) parts of a step
  // exact: tau * f + grad(phi) cancels to O(1) from terms of size tau.
  rhs2_.col(0) = fvec_;
  rhs2_.col(1) = gphi_;
  ldlt_.solveInPlace(rhs2_);
  hf_ = rhs2_.col(0);
  hp_ = rhs2_.col(1);
  a_ = fvec_.dot(hf_);
  bq_ = fvec_.dot(hp_);
  cq_ = gphi_.dot(hp_);
}

void BarrierSolver::factorise() {
  ldlt_.compute(h_);
  if (ldlt_.info() == Eigen::Success && (ldlt_.vectorD().array() > 0).all()) return;
  // The curvature of the nearly active rows (~1/slack^2) can swamp a weakly curved direction
  // (a flat face of a degenerate optimum) to a zero or negative pivot by rounding. A small
  // relative diagonal shift restores a descent direction; it only shortens steps along that
  // direction, along which the objective is (nearly) flat.
  diag_ = h_.diagonal();
  for (S shift = S(1e-12); shift <= S(1e-6); shift *= 100) {
    h_.diagonal() = diag_ * (1 + shift);
    ldlt_.compute(h_);
    if (ldlt_.info() == Eigen::Success && (ldlt_.vectorD().array() > 0).all()) return;
  }
}

void BarrierSolver::mapDirection() {
  dgw_.noalias() = q_.leftCols(ny_) * d_.segment(1, ny_);
  du_.noalias() = (*phi_) * dgw_.tail(r_);
  du_.array() += dgw_(0);
  dsa_ = du_;
  dsa_.array() -= d_(0);
  dse_ = du_;
  if (cone_) {
    const S ds = d_(n_ - 1);
    const auto dw = dgw_.tail(r_);
    p1_ = s_ * ds - w_.dot(dw);
    p2_ = ds * ds - dw.squaredNorm();
  }
}

S BarrierSolver::maxDualStep(const Vec& dya, const Vec& dye) const {
  S hi = std::numeric_limits<S>::infinity();
  for (int j = 0; j < m_; ++j) {
    if (dya(j) < 0) hi = std::min(hi, ya_(j) / -dya(j));
    if (dye(j) < 0) hi = std::min(hi, ye_(j) / -dye(j));
  }
  return hi;
}

S BarrierSolver::lineSearch(S tau) const {
  const S inf = std::numeric_limits<S>::infinity();
  // Neighbourhood of the path: no slack may fall below kNeighbourhood times the value its
  // multiplier asks for (1 / (tau y)); one already below may at most halve.
  S hi = inf;
  for (int j = 0; j < m_; ++j) {
    if (dsa_(j) < 0) {
      const S floor = std::min(S(kNeighbourhood) / (tau * ya_(j)), S(0.5) * sa_(j));
      hi = std::min(hi, (sa_(j) - floor) / -dsa_(j));
    }
    if (dse_(j) < 0) {
      const S floor = std::min(S(kNeighbourhood) / (tau * ye_(j)), S(0.5) * se_(j));
      hi = std::min(hi, (se_(j) - floor) / -dse_(j));
    }
  }
  if (cone_) hi = std::min(hi, coneStepLimit(cone_slack_, p1_, p2_, s_, d_(n_ - 1)));
  // A recession direction (the unbounded case) has no upper limit; a long finite cap lets the
  // objective run below c_min within a few steps.
  if (!(hi < inf)) hi = S(1e4);
  // Exact minimisation of F_tau along d (barrier_core.h), from h = 0.
  const BarrierLine line(tau * fvec_.dot(d_), sa_, dsa_, se_, dse_, cone_, cone_slack_, p1_, p2_);
  const S h = minimiseAlongLine(line, 0, hi, 12, S(kLineSearchDecrement * kLineSearchDecrement));
  return h > 0 ? h : S(1);
}

bool BarrierSolver::takePrimalStep(S h) {
  const int is = n_ - 1;
  for (int bt = 0; bt < kMaxBacktracks && h > 0; ++bt, h *= S(0.5)) {
    w_try_ = w_ + h * dgw_.tail(r_);
    const S s_try = cone_ ? s_ + h * d_(is) : s_;
    S cone_try = 0;
    if (!slacks(t_ + h * d_(0), g0_ + h * dgw_(0), w_try_, s_try, u_try_, sa_try_, se_try_,
                cone_try))
      continue;
    t_ += h * d_(0);
    g0_ += h * dgw_(0);
    w_.swap(w_try_);
    s_ = s_try;
    cone_slack_ = cone_try;
    u_.swap(u_try_);
    sa_.swap(sa_try_);
    se_.swap(se_try_);
    return true;
  }
  return false;
}

void BarrierSolver::centreCone(S tau) {
  // argmin_s tau eps s / alpha - log(s^2 - ||w||^2), with the slack in closed form (no
  // cancellation): s^2 - ||w||^2 = 2 (1 + R) / k^2.
  if (!cone_) return;
  s_ = coneCentre(tau * eps_ / alpha_, w_.squaredNorm(), &cone_slack_);
}

S BarrierSolver::trueObjective() const {
  return -t_ + (g0_ + b_.dot(w_) + eps_ * w_.norm()) / alpha_;
}

bool BarrierSolver::provesUnbounded() const {
  // The margin scales with the terms of the objective and the losses.
  const S magnitude =
      std::abs(t_) + (std::abs(g0_) + std::abs(b_.dot(w_)) + eps_ * w_.norm()) / alpha_ + c_scale_;
  return provesEmptyDual(trueObjective(), c_min_, magnitude);
}

S BarrierSolver::certify(S tau, Outcome& out) {
  const S inf = std::numeric_limits<S>::infinity();
  // Barrier Newton direction at tau. The multipliers it corrects satisfy stationarity exactly
  // (sum y = 1, sum (y + z) = 1/alpha; the cone's dual is the linearised barrier gradient), and
  // the first-order correction cancels the rounding error of tiny slacks.
  wa_ = sa_.cwiseInverse().cwiseAbs2();
  we_ = se_.cwiseInverse().cwiseAbs2();
  assemble(wa_, we_);
  if (ldlt_.info() != Eigen::Success) return inf;
  d_ = -(tau * hf_ + hp_);
  mapDirection();
  out.dbound_dc.resize(m_);
  out.mu.resize(m_);
  for (int j = 0; j < m_; ++j) {
    const S y = (1 - dsa_(j) / sa_(j)) / (tau * sa_(j));
    const S z = (1 - dse_(j) / se_(j)) / (tau * se_(j));
    out.dbound_dc(j) = y;
    out.mu(j) = alpha_ * (y + z);
  }
  // Weak duality: every mu in the simplex and the ball has CVaR^mu(c) <= B, so
  // f(x) - CVaR^mu(c) bounds the error of the feasible x, whatever produced it.
  mu_cert_ = out.mu.cwiseMax(S(0));
  const S total = mu_cert_.sum();
  if (!(total > 0)) return inf;
  mu_cert_ /= total;
  out.mu = mu_cert_;
  tmp_m_ = mu_cert_ - *beta_;
  tmp_r_.noalias() = phi_->transpose() * tmp_m_;
  // On the central path the multipliers lie strictly inside the ball; the linear solve's error
  // can put them outside by some delta (always so for eps = 0). mu is then feasible for radius
  // eps + delta, and B(eps) >= B(eps + delta) - delta ||w*|| / alpha because a minimiser for eps
  // is feasible for eps + delta at that extra cost; the iterate's ||w|| stands in for ||w*||.
  const S delta = std::max(S(0), tmp_r_.norm() - eps_);
  return trueObjective() - tailMean(mu_cert_) + delta * w_.norm() / alpha_;
}

S BarrierSolver::tailMean(const Vec& mu) const {
  S remaining = alpha_, tail = 0;
  for (const int j : order_) {
    const S take = std::min(mu(j), remaining);
    tail += take * (*losses_)(j);
    remaining -= take;
    if (remaining <= 0) break;
  }
  return tail / alpha_;
}

bool BarrierSolver::zeroRadiusInClosedForm(Outcome& out) {
  // G^T = Q R P^T with R = [R1; 0], R1 m x m upper triangular, so G^T lambda = (1, b) reads
  // R1 P^T lambda = alpha (Q^T (1, b) / alpha).head(m).
  const auto r1 = qr_.matrixR().topLeftCorner(m_, m_).template triangularView<Eigen::Upper>();
  mu_cert_ = r1.solve(alpha_ * fy_.head(m_));
  tmp_m_ = qr_.colsPermutation() * mu_cert_;  // lambda
  const S scale = tmp_m_.cwiseAbs().maxCoeff();
  if (tmp_m_.minCoeff() > S(1e-9) * scale) return false;  // interior: the barrier applies
  out.converged = true;
  out.iterations = 0;
  if (tmp_m_.minCoeff() < -S(1e-12) * scale) {
    out.bounded = false;
    out.bound = -std::numeric_limits<S>::infinity();
    out.gap = 0;
    out.t = t_;
    out.g0 = g0_;
    out.w = w_;
    out.mu.resize(0);
    out.dbound_dc.resize(0);
    return true;
  }
  out.mu = tmp_m_.cwiseMax(S(0));
  out.mu /= out.mu.sum();
  // Minimiser: t = -VaR, u_j = (c_j + t)_+, and (g0, w) = Q1 R1^{-T} P^T u.
  out.dbound_dc.setZero(m_);
  S remaining = alpha_, var = (*losses_)(order_[0]);
  for (const int j : order_) {
    if (remaining <= 0) break;
    const S take = std::min(out.mu(j), remaining);
    out.dbound_dc(j) = take / alpha_;
    remaining -= take;
    var = (*losses_)(j);
  }
  t_ = -var;
  u_ = (losses_->array() + t_).cwiseMax(S(0)).matrix();
  mu_cert_ = qr_.colsPermutation().transpose() * u_;
  r1.transpose().solveInPlace(mu_cert_);
  dgw_.noalias() = q_.leftCols(m_) * mu_cert_;
  g0_ = dgw_(0);
  w_ = dgw_.tail(r_);
  out.t = t_;
  out.g0 = g0_;
  out.w = w_;
  out.bound = trueObjective();
  out.gap = 0;
  return true;
}

void BarrierSolver::solve(const Vec& c, const Vec& beta, const Mat& phi, S eps, S alpha, S tol,
                          Outcome& out) {
  setUp(c, beta, phi, eps, alpha);
  out.iterations = 0;
  out.converged = false;
  out.bounded = true;
  out.gap = std::numeric_limits<S>::infinity();

  t_ = 0;
  g0_ = std::max(c.maxCoeff(), S(0)) + 1;
  w_.setZero();
  s_ = 1;
  slacks(t_, g0_, w_, s_, u_, sa_, se_, cone_slack_);
  bool unbounded = !cone_ && !nullSpaceObjectiveVanishes();
  if (!unbounded && !cone_ && k_ == m_ && zeroRadiusInClosedForm(out)) return;

  // Start where the central gap nu / tau equals what is known of the start's gap, f0 - c_min.
  const S f0 = -t_ + (g0_ + eps * s_) / alpha;
  S tau = nu_ / (f0 - c_min_);
  // The margin over nu / tol leaves room for the off-centre part of the final gap.
  const S tau_final = S(1.05) * nu_ / tol;
  centreCone(tau);
  ya_ = (tau * sa_).cwiseInverse();
  ye_ = (tau * se_).cwiseInverse();

  while (!unbounded) {
    // Primal-dual metric, kept within a factor kMetricSafeguard of the barrier Hessian.
    for (int j = 0; j < m_; ++j) {
      const S pa = 1 / (sa_(j) * sa_(j)), pe = 1 / (se_(j) * se_(j));
      const S lo = S(1) / S(kMetricSafeguard), hi = S(kMetricSafeguard);
      wa_(j) = std::clamp(tau * ya_(j) / sa_(j), pa * lo, pa * hi);
      we_(j) = std::clamp(tau * ye_(j) / se_(j), pe * lo, pe * hi);
    }
    assemble(wa_, we_);
    if (ldlt_.info() != Eigen::Success) break;
    d_ = -(tau * hf_ + hp_);
    const S lam2 = std::max(S(0), tau * tau * a_ + S(2) * tau * bq_ + cq_);
    if (lam2 <= S(kCentredDecrement * kCentredDecrement) && tau < tau_final) {
      tau = std::min(tau * S(kTauGrowth), tau_final);
      centreCone(tau);
      continue;
    }
    if (tau >= tau_final && lam2 <= S(kFinalDecrement * kFinalDecrement)) {
      out.gap = certify(tau, out);
      if (out.gap <= tol) {
        out.converged = true;
        break;
      }
      // Not certified yet: take the barrier Newton step just computed.
    } else {
      mapDirection();
    }
    if (out.iterations >= kMaxNewtonSteps) break;
    const S h = lineSearch(tau);
    // Multipliers: primal-dual linearisation of slack * y = 1 / tau along the step.
    dya_ = (S(1) / tau - ya_.cwiseProduct(dsa_).array()).matrix().cwiseQuotient(sa_) - ya_;
    dye_ = (S(1) / tau - ye_.cwiseProduct(dse_).array()).matrix().cwiseQuotient(se_) - ye_;
    const S hd = std::min(S(1), S(kStepFraction) * maxDualStep(dya_, dye_));
    if (!takePrimalStep(h)) break;  // rounding stall: x is still feasible
    centreCone(tau);
    ya_ += hd * dya_;
    ye_ += hd * dye_;
    ++out.iterations;
    unbounded = provesUnbounded();
  }

  out.t = t_;
  out.g0 = g0_;
  out.w = w_;
  if (unbounded) {
    out.bounded = false;
    out.converged = true;
    out.bound = -std::numeric_limits<S>::infinity();
    out.gap = 0;
    out.mu.resize(0);
    out.dbound_dc.resize(0);
    return;
  }
  if (!out.converged) out.gap = certify(tau, out);
  out.bound = trueObjective();
}

void validate(const CertifiedBoundInput& in, double tolerance) {
  const auto m = in.c.size();
  if (m < 1) throw std::invalid_argument("certifiedBound: c is empty");
  if (in.beta.size() != m)
    throw std::invalid_argument("certifiedBound: beta has " + std::to_string(in.beta.size()) +
                                " entries, c has " + std::to_string(m));
  if (in.phi.rows() != m)
    throw std::invalid_argument("certifiedBound: phi has " + std::to_string(in.phi.rows()) +
                                " rows, c has " + std::to_string(m) + " entries");
  if (!(in.alpha > 0 && in.alpha < 1))
    throw std::invalid_argument("certifiedBound: alpha must lie in (0,1)");
  if (!(in.epsilon >= 0) || !std::isfinite(in.epsilon))
    throw std::invalid_argument("certifiedBound: epsilon must be finite and >= 0");
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    throw std::invalid_argument("certifiedBound: tolerance must be finite and > 0");
  if (!in.c.allFinite() || !in.beta.allFinite() || !in.phi.allFinite())
    throw std::invalid_argument("certifiedBound: non-finite data");
}

}  // namespace

struct CertifiedBoundSolver::Impl {
  BarrierSolver solver;
  Outcome outcome;
};

CertifiedBoundSolver::CertifiedBoundSolver() : impl_(std::make_unique<Impl>()) {}
CertifiedBoundSolver::~CertifiedBoundSolver() = default;
CertifiedBoundSolver::CertifiedBoundSolver(CertifiedBoundSolver&&) noexcept = default;
CertifiedBoundSolver& CertifiedBoundSolver::operator=(CertifiedBoundSolver&&) noexcept = default;

void CertifiedBoundSolver::solve(const CertifiedBoundInput& in, double tolerance,
                                 CertifiedBoundResult& out) {
  validate(in, tolerance);
  Outcome& o = impl_->outcome;
  impl_->solver.solve(in.c, in.beta, in.phi, in.epsilon, in.alpha, tolerance, o);
  out.bound = o.bound;
  out.bounded = o.bounded;
  out.converged = o.converged;
  out.iterations = o.iterations;
  out.t = o.t;
  out.g0 = o.g0;
  out.w = o.w;
  out.gap = o.gap;
  out.mu = o.mu;
  out.dbound_dc = o.dbound_dc;
}

CertifiedBoundResult certifiedBound(const CertifiedBoundInput& in, double tolerance) {
  CertifiedBoundSolver solver;
  CertifiedBoundResult out;
  solver.solve(in, tolerance, out);
  return out;
}

double discreteCvar(const Eigen::VectorXd& c, const Eigen::VectorXd& mu, double alpha) {
  const auto m = c.size();
  if (m < 1 || mu.size() != m)
    throw std::invalid_argument("discreteCvar: c and mu must be non-empty and of equal size");
  if (!(alpha > 0 && alpha < 1))
    throw std::invalid_argument("discreteCvar: alpha must lie in (0,1)");
  if (!c.allFinite() || !mu.allFinite())
    throw std::invalid_argument("discreteCvar: non-finite data");
  const double total = mu.sum();
  if (mu.minCoeff() < -1e-8 || std::abs(total - 1) > 1e-8)
    throw std::invalid_argument("discreteCvar: mu is not a probability vector");

  // The tail mean: walk the values from the worst down until alpha of the mass is used.
  std::vector<Eigen::Index> order(static_cast<size_t>(m));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::sort(order.begin(), order.end(),
            [&](Eigen::Index a, Eigen::Index b) { return c(a) > c(b); });
  double remaining = alpha;
  double tail = 0;
  for (const Eigen::Index j : order) {
    const double take = std::min(std::max(mu(j), 0.0) / total, remaining);
    tail += take * c(j);
    remaining -= take;
    if (remaining <= 0) break;
  }
  return tail / alpha;
}

}  // namespace drcmpc
