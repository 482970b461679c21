#include "core/risk/smoothed_certificate.h"

#include "core/risk/certified_bound.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace drcmpc {
namespace {

// Newton's method stops once the decrement lambda (in the barrier's own metric) is below this:
// the value is then within about mu sqrt(nu) lambda of the centre's, far below any tolerance the
// planner uses, so that values and derivatives are consistent for the outer solver.
constexpr double kFinalDecrement = 1e-10;
// At small mu the decrement may stop shrinking above kFinalDecrement (rounding); below this it
// counts as converged then.
constexpr double kRoundingDecrement = 1e-6;
// Path following of a cold start: each stage centres to this decrement, then divides mu by
// kMuShrink; the first stage's mu is the start point's best, at most kMuStart. With the exact
// line search a factor of 10, 30 or 100 took the same 16-22 steps on the test instances.
constexpr double kStageDecrement = 0.5;
constexpr double kMuShrink = 10.0;
constexpr double kMuStart = 10.0;
// Steps per centring: quadratic convergence needs a handful; the cap only stops a stall (or a
// barrier problem that is unbounded below, which costs every evaluation it happens at).
constexpr int kMaxStageSteps = 50;
constexpr int kMaxWarmSteps = 25;
constexpr int kMaxBacktracks = 60;
// Cold starts from the exact solver from this many samples on (coldStart()).
constexpr int kManySamples = 48;
// A centring whose decrement has not halved over this many steps, while Newton's method should
// converge quadratically (decrement^2 below kStallDecrement), is following a direction along
// which the barrier problem is unbounded or nearly so (the ball barely holds a distribution):
// stop instead of spending every remaining step (it had cost 350 steps per evaluation).
constexpr int kStallSteps = 8;
constexpr double kStallDecrement = 10.0;

std::atomic<long> g_failed_solves{0};

void countFailure(int& failures) {
  ++failures;
  g_failed_solves.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

long SmoothedCertificate::failedSolvesInProcess() {
  return g_failed_solves.load(std::memory_order_relaxed);
}

void SmoothedCertificate::setFeatures(const Mat& phi) {
  if (phi.rows() < 1 || phi.cols() < 1 || !phi.allFinite())
    throw std::invalid_argument("SmoothedCertificate: features must be a non-empty finite matrix");
  const int m = static_cast<int>(phi.rows()), r = static_cast<int>(phi.cols());
  if (m != m_ || r != r_) has_solution_ = false;
  m_ = m;
  r_ = r;
  n_ = r + 3;
  basis_.compute(phi);
  k_ = basis_.rank();
  const Mat& q = basis_.q();
  kmat_ = basis_.kmat();
  phi_ = phi;
  phi_gram_.compute(phi.transpose() * phi);
  wmap_ = q.bottomRows(r);
  z0_ = q.row(0).transpose();
  for (Vec* v : {&sa_, &se_, &sa_try_, &se_try_, &tmp_m_, &gc_, &a1v_, &a2v_}) v->setZero(m);
  for (Vec* v : {&grad_, &dz_, &vp_, &qmv_}) v->setZero(n_);
  if (z_.size() != n_) z_.setZero(n_);
  z_try_.setZero(n_);
  hess_.setZero(n_, n_);
  f_.setZero(n_);
}

void SmoothedCertificate::setParameters(double epsilon, double alpha, double gap) {
  if (m_ == 0) throw std::invalid_argument("SmoothedCertificate: setFeatures first");
  if (!(epsilon > 0) || !std::isfinite(epsilon))
    throw std::invalid_argument("SmoothedCertificate: epsilon must be finite and > 0");
  if (!(alpha > 0 && alpha < 1))
    throw std::invalid_argument("SmoothedCertificate: alpha must lie in (0, 1)");
  if (!(gap > 0) || !std::isfinite(gap))
    throw std::invalid_argument("SmoothedCertificate: gap must be finite and > 0");
  eps_ = epsilon;
  alpha_ = alpha;
  gap_ = gap;
  mu_ = gap / (2.0 * m_ + 2.0);
}

double SmoothedCertificate::g0() const { return z0_.dot(z_.segment(1, r_ + 1)); }

SmoothedCertificate::Vec SmoothedCertificate::w() const { return wmap_ * z_.segment(1, r_ + 1); }

bool SmoothedCertificate::slacks(const Vec& z) {
  se_try_.noalias() = kmat_ * z.segment(1, k_);
  sa_try_ = se_try_ - c_;
  sa_try_.array() -= z(0);
  if (!((sa_try_.array() > 0).all() && (se_try_.array() > 0).all())) return false;
  const double nw = (wmap_ * z.segment(1, r_ + 1)).norm(), s = z(n_ - 1);
  if (!(s > nw)) return false;
  // Factored so that a point near the cone's boundary keeps its relative accuracy.
  cone_slack_try_ = (s - nw) * (s + nw);
  return cone_slack_try_ > 0 && std::isfinite(cone_slack_try_);
}

void SmoothedCertificate::newtonSystem(double mu) {
  const int is = n_ - 1;
  const auto yt = z_.segment(1, r_ + 1);
  const Vec wv = wmap_ * yt;
  const Vec wtw = wmap_.transpose() * wv;  // W^T w
  const double s = z_(is);
  // Gradient of phi / mu = f^T z / mu + Psi(z).
  grad_ = f_ / mu;
  grad_(0) += sa_.cwiseInverse().sum();
  tmp_m_ = sa_.cwiseInverse() + se_.cwiseInverse();
  grad_.segment(1, k_).noalias() -= kmat_.transpose() * tmp_m_;
  grad_.segment(1, r_ + 1) += (2.0 / cone_slack_) * wtw;
  grad_(is) -= 2.0 * s / cone_slack_;
  // Hessian of Psi: the rows' sum of a a^T / s^2, then the cone's.
  hess_.setZero();
  const Vec i1 = sa_.cwiseInverse().cwiseAbs2(), i2 = se_.cwiseInverse().cwiseAbs2();
  hess_(0, 0) = i1.sum();
  hess_.block(1, 0, k_, 1).noalias() = -kmat_.transpose() * i1;
  hess_.block(0, 1, 1, k_) = hess_.block(1, 0, k_, 1).transpose();
  tmp_m_ = (i1 + i2).cwiseSqrt();
  kd_.noalias() = tmp_m_.asDiagonal() * kmat_;
  hess_.block(1, 1, k_, k_).noalias() = kd_.transpose() * kd_;
  // -log(s^2 - ||W y||^2): 4 W^T w w^T W / q^2 + 2 W^T W / q, with W^T W = I - z0 z0^T.
  auto hyy = hess_.block(1, 1, r_ + 1, r_ + 1);
  hyy.noalias() += (4.0 / (cone_slack_ * cone_slack_)) * wtw * wtw.transpose();
  hyy.diagonal().array() += 2.0 / cone_slack_;
  hyy.noalias() -= (2.0 / cone_slack_) * z0_ * z0_.transpose();
  hess_.block(1, is, r_ + 1, 1) = (-4.0 * s / (cone_slack_ * cone_slack_)) * wtw;
  hess_.block(is, 1, 1, r_ + 1) = hess_.block(1, is, r_ + 1, 1).transpose();
  hess_(is, is) = 2.0 * (s * s + wv.squaredNorm()) / (cone_slack_ * cone_slack_);
  // Jacobi scaling before the factorisation: the rows' curvatures span many orders of magnitude
  // (1/s^2 of far samples' rows against nearly active ones), and a factorisation of the scaled
  // matrix keeps each direction's relative accuracy.
  scale_ = hess_.diagonal().cwiseMax(std::numeric_limits<double>::min()).cwiseSqrt().cwiseInverse();
  ldlt_.compute(scale_.asDiagonal() * hess_ * scale_.asDiagonal());
  factored_ = ldlt_.info() == Eigen::Success && (ldlt_.vectorD().array() > 0).all();
}

double SmoothedCertificate::lineSearch(double mu) {
  // Exact minimisation of phi / mu along dz_ by safeguarded Newton in the step length h: the
  // restriction of a self-concordant function to a line is self-concordant, so a few O(m)
  // iterations give the minimiser, usually a step far longer than the damped 1 / (1 + lambda).
  dse_.noalias() = kmat_ * dz_.segment(1, k_);
  dsa_ = dse_;
  dsa_.array() -= dz_(0);
  const Vec wv = wmap_ * z_.segment(1, r_ + 1), dw = wmap_ * dz_.segment(1, r_ + 1);
  const double s = z_(n_ - 1), ds = dz_(n_ - 1);
  const double p1 = s * ds - wv.dot(dw), p2 = ds * ds - dw.squaredNorm();
  double hi = std::numeric_limits<double>::infinity();
  for (int j = 0; j < m_; ++j) {
    if (dsa_(j) < 0) hi = std::min(hi, -sa_(j) / dsa_(j));
    if (dse_(j) < 0) hi = std::min(hi, -se_(j) / dse_(j));
  }
  hi = std::min(hi, coneStepLimit(cone_slack_, p1, p2, s, ds));
  if (!(hi < std::numeric_limits<double>::infinity())) hi = 1e6;
  const BarrierLine line(f_.dot(dz_) / mu, sa_, dsa_, se_, dse_, true, cone_slack_, p1, p2);
  const double h = minimiseAlongLine(line, std::min(1.0, 0.5 * hi), hi, 30, 1e-12);
  return h;
}

bool SmoothedCertificate::centre(double mu, double decrement, int max_steps) {
  double previous = std::numeric_limits<double>::infinity();
  double history[kStallSteps] = {};  // the last kStallSteps decrements^2
  for (int it = 0;; ++it) {
    newtonSystem(mu);
    if (!factored_) return false;
    dz_ = -newtonSolve(grad_);
    const double lam2 = -grad_.dot(dz_);
    if (!std::isfinite(lam2) || lam2 < 0) return false;
    if (lam2 <= decrement * decrement) return true;
    // At small mu the gradient f / mu + grad Psi cancels between large terms: once Newton's
    // quadratic convergence stops (the decrement no longer shrinks) rounding is the floor.
    if (lam2 <= kRoundingDecrement * kRoundingDecrement && lam2 > 0.25 * previous) return true;
    previous = lam2;
    history[it % kStallSteps] = lam2;
    if (it >= kStallSteps && lam2 < kStallDecrement && lam2 > 0.5 * history[(it + 1) % kStallSteps])
      return false;
    if (it >= max_steps) return false;
    // Near the centre the Newton step itself is best (quadratic convergence); further out the
    // exact line search along it. The backtracking only absorbs rounding.
    double h = lam2 < 1e-2 ? 1.0 : lineSearch(mu);
    bool moved = false;
    for (int bt = 0; bt < kMaxBacktracks && h > 0; ++bt, h *= 0.5) {
      z_try_ = z_ + h * dz_;
      if (!slacks(z_try_)) continue;
      z_.swap(z_try_);
      sa_.swap(sa_try_);
      se_.swap(se_try_);
      cone_slack_ = cone_slack_try_;
      moved = true;
      break;
    }
    ++steps_;
    if (!moved) return false;
    // Every distribution's CVaR is at least min_j c_j, so a feasible value below it proves the
    // dual empty (B = -inf): the barrier problem has no minimiser, stop looking for one.
    if (provesUnbounded()) {
      unbounded_ = true;
      return false;
    }
  }
}

bool SmoothedCertificate::provesUnbounded() const {
  return provesEmptyDual(f_.dot(z_), c_.minCoeff(), 1.0 + c_.cwiseAbs().maxCoeff());
}

bool SmoothedCertificate::coldStart() {
  // Few samples: a primal path following is fastest (16-22 steps at m = 9). Many: it needs
  // O(nu) steps per stage where many rows are far from active (it stalled at m = 257), and the
  // exact solver's primal-dual path gives the start. Each falls back to the other.
  if (m_ < kManySamples) return pathFollowing() || (!unbounded_ && fromExactSolver());
  return fromExactSolver() || (!unbounded_ && pathFollowing());
}

bool SmoothedCertificate::fromExactSolver() {
  // From the exact bound solver's final iterate (core/risk/certified_bound.h) at tolerance gap:
  // its primal-dual path following ends near the centre for tau = 1 / mu (it stops at
  // tau = 1.05 nu / tolerance), so a few Newton steps centre it.
  if (!exact_) exact_ = std::make_unique<CertifiedBoundSolver>();
  exact_in_.c = c_;
  // Any beta with Phi^T beta = b will do (the solver sees beta only through Phi^T beta):
  // the least-norm one.
  exact_in_.beta = phi_ * phi_gram_.solve(b_);
  exact_in_.phi = phi_;
  exact_in_.epsilon = eps_;
  exact_in_.alpha = alpha_;
  exact_->solve(exact_in_, gap_, exact_out_);
  steps_ += exact_out_.iterations;
  if (exact_out_.bounded && exact_out_.w.size() == r_) {
    Vec gw(r_ + 1);
    gw(0) = exact_out_.g0;
    gw.tail(r_) = exact_out_.w;
    z_(0) = exact_out_.t;
    z_.segment(1, r_ + 1).noalias() = z0_ * gw(0);
    z_.segment(1, r_ + 1).noalias() += wmap_.transpose() * gw.tail(r_);
    // s from the cone's centre for this w at mu (as the exact solver's centreCone does).
    z_(n_ - 1) = coneCentre(eps_ / (alpha_ * mu_), exact_out_.w.squaredNorm());
    if (slacks(z_)) {
      sa_ = sa_try_;
      se_ = se_try_;
      cone_slack_ = cone_slack_try_;
      if (centre(mu_, kFinalDecrement, kMaxStageSteps)) return true;
    }
  } else if (!exact_out_.bounded) {
    unbounded_ = true;
  }
  return false;
}

bool SmoothedCertificate::pathFollowing() {
  // (g0, w) = (1, 0): every se = 1; t puts every sa >= 1; s = 1 inside the cone.
  z_.setZero(n_);
  z_.segment(1, r_ + 1) = z0_;
  z_(0) = (1.0 - c_.array()).minCoeff() - 1.0;
  z_(n_ - 1) = 1.0;
  if (!slacks(z_)) return false;
  sa_ = sa_try_;
  se_ = se_try_;
  cone_slack_ = cone_slack_try_;
  // Start at the mu whose centre the start point is nearest (in the barrier's metric): with
  // g = grad Psi, lambda^2(mu) = a / mu^2 + 2 b / mu + c is least at mu = -a / b; but at most
  // kMuStart / nu, since with unit slacks t's centring condition mu sum_j 1 / sa_j = 1 asks
  // for mu ~ 1 / m.
  newtonSystem(1.0);
  if (!factored_) return false;
  grad_ -= f_;  // grad Psi alone
  dz_ = newtonSolve(f_);
  const double a = f_.dot(dz_), b = grad_.dot(dz_);
  const double mu_start = std::min(b < 0 ? -a / b : kMuStart, kMuStart / (2.0 * m_ + 2.0));
  for (double mu = std::max(mu_start, mu_);; mu = std::max(mu / kMuShrink, mu_)) {
    const bool last = mu <= mu_;
    if (!centre(mu, last ? kFinalDecrement : kStageDecrement, kMaxStageSteps)) return false;
    if (last) return true;
  }
}

bool SmoothedCertificate::solve(const Vec& c, const Vec& b) {
  if (c.size() != m_ || b.size() != r_)
    throw std::invalid_argument("SmoothedCertificate::solve: c has " + std::to_string(c.size()) +
                                " entries and b " + std::to_string(b.size()) + ", expected " +
                                std::to_string(m_) + " and " + std::to_string(r_));
  if (!(mu_ > 0)) throw std::invalid_argument("SmoothedCertificate: setParameters first");
  // Translation equivariance: G(c + k 1) = G(c) + k exactly (t absorbs the shift), so the inner
  // problem is solved at c - max_j c_j, where its slacks and t are O(1) however far the samples
  // are (at c ~ -50 cold starts had needed 40-90 steps, and some stalled); derivatives are
  // unchanged. A warm start's t moves with the shift.
  const double shift = c.maxCoeff();
  if (has_solution_) z_(0) += shift - shift_;
  shift_ = shift;
  c_ = c.array() - shift;
  // f = grad_z F0: -1 on t, Q^T (1, b) / alpha on the rotated (g0, w), eps / alpha on s.
  fgw_.resize(r_ + 1);
  fgw_(0) = 1.0;
  fgw_.tail(r_) = b;
  b_ = b;
  f_(0) = -1.0;
  f_.segment(1, r_ + 1).noalias() = z0_ * (fgw_(0) / alpha_);
  f_.segment(1, r_ + 1).noalias() += wmap_.transpose() * (b / alpha_);
  f_(n_ - 1) = eps_ / alpha_;
  steps_ = 0;
  unbounded_ = false;

  bool ok = false;
  if (has_solution_) {
    // Warm: keep (g0, w, s); lower t so that the smallest sa is no smaller than it was.
    const double floor = sa_.minCoeff();
    se_.noalias() = kmat_ * z_.segment(1, k_);
    const double lowest = (se_ - c_).minCoeff() - z_(0);
    if (lowest < floor) z_(0) -= floor - lowest;
    if (slacks(z_)) {
      sa_ = sa_try_;
      se_ = se_try_;
      cone_slack_ = cone_slack_try_;
      ok = centre(mu_, kFinalDecrement, kMaxWarmSteps);
    }
  }
  if (!ok && !unbounded_) ok = coldStart();
  has_solution_ = ok;
  if (!ok) {
    countFailure(failed_solves_);
    value_ = std::numeric_limits<double>::quiet_NaN();
    return false;
  }
  value_ = f_.dot(z_) + shift_;
  if (provesUnbounded()) {
    countFailure(failed_solves_);
    has_solution_ = false;
    value_ = std::numeric_limits<double>::quiet_NaN();
    return false;
  }
  derivatives();
  // Far from the central path (Ipopt's trial points, a ball that barely holds a distribution)
  // the Newton matrix can be so ill-conditioned that the implicit derivatives overflow although
  // the centring converged: a row without finite derivatives is not evaluated either (the outer
  // solver backtracks), never handed over as NaN.
  if (!std::isfinite(value_) || !gc_.allFinite() || !gb_.allFinite()) {
    countFailure(failed_solves_);
    has_solution_ = false;
    value_ = std::numeric_limits<double>::quiet_NaN();
    return false;
  }
  return true;
}

void SmoothedCertificate::derivatives() {
  // ldlt_ holds grad^2 Psi at z_ (the last centring test was taken there); v' = mu v.
  vp_ = newtonSolve(f_);
  a2v_.noalias() = kmat_ * vp_.segment(1, k_);
  a1v_ = a2v_;
  a1v_.array() -= vp_(0);
  gc_ = a1v_.cwiseQuotient(sa_.cwiseAbs2());
  gb_ = (w() - wmap_ * vp_.segment(1, r_ + 1) / mu_) / alpha_;
}

void SmoothedCertificate::chain(const Mat& Cx, const Mat& Bx, Vec& grad, Mat& hess) {
  const int nx = static_cast<int>(Cx.cols()), is = n_ - 1;
  grad.noalias() = Cx.transpose() * gc_;
  grad.noalias() += Bx.transpose() * gb_;

  // f_x = df/dx: only the rotated (g0, w) block depends on b.
  fx_.setZero(n_, nx);
  fx_.middleRows(1, r_ + 1).noalias() = wmap_.transpose() * Bx / alpha_;
  // dz/dx = -H^{-1} dF/dx, dF/dx = -mu sum_j a1_j Cx_j / sa_j^2 + f_x, with H = mu grad^2 Psi.
  const Vec i1 = sa_.cwiseInverse().cwiseAbs2();
  rhs_.setZero(n_, nx);
  rhs_.row(0).noalias() = -(i1.transpose() * Cx);
  rhs_.middleRows(1, k_).noalias() = kmat_.transpose() * (i1.asDiagonal() * Cx);
  rhs_ -= fx_ / mu_;
  jx_ = newtonSolve(rhs_);

  hess.noalias() = jx_.transpose() * fx_;
  hess += hess.transpose().eval();
  // Rows: 2 sum_k (a_k . v') / s_k^3 D_k D_k^T, D1_j = a1_j^T J - Cx_j, D2_j = a2_j^T J.
  d2_.noalias() = kmat_ * jx_.middleRows(1, k_);
  d1_ = d2_ - Cx;
  d1_.rowwise() -= jx_.row(0);
  tmp_m_ = 2.0 * a1v_.cwiseQuotient(sa_.cwiseAbs2().cwiseProduct(sa_));
  hess.noalias() += d1_.transpose() * tmp_m_.asDiagonal() * d1_;
  tmp_m_ = 2.0 * a2v_.cwiseQuotient(se_.cwiseAbs2().cwiseProduct(se_));
  hess.noalias() += d2_.transpose() * tmp_m_.asDiagonal() * d2_;
  // Cone: -J^T T_v' J, T_v' = (gq (Qm v')^T + (Qm v') gq^T + (gq . v') Qm) / q^2
  //                             - 2 (gq . v') gq gq^T / q^3,
  // gq = grad q = (0, -2 W^T w, 2u), Qm = grad^2 q = diag(0, -2 W^T W, 2).
  const auto yt = z_.segment(1, r_ + 1);
  const Vec wv = wmap_ * yt;
  Vec gradq = Vec::Zero(n_);
  gradq.segment(1, r_ + 1) = -2.0 * (wmap_.transpose() * wv);
  gradq(is) = 2.0 * z_(is);
  qmv_.setZero(n_);
  qmv_.segment(1, r_ + 1) = -2.0 * (wmap_.transpose() * (wmap_ * vp_.segment(1, r_ + 1)));
  qmv_(is) = 2.0 * vp_(is);
  const double sv = gradq.dot(vp_);
  gq_ = jx_.transpose() * gradq;
  const Vec qv = jx_.transpose() * qmv_;
  const Mat wj = wmap_ * jx_.middleRows(1, r_ + 1);
  Mat jqj = -2.0 * (wj.transpose() * wj);
  jqj.noalias() += 2.0 * jx_.row(is).transpose() * jx_.row(is);
  const double q2 = cone_slack_ * cone_slack_;
  hess -= (gq_ * qv.transpose() + qv * gq_.transpose() + sv * jqj) / q2;
  hess += (2.0 * sv / (q2 * cone_slack_)) * gq_ * gq_.transpose();
  hess = 0.5 * (hess + hess.transpose()).eval();
  // The gradient is finite (solve() refused the row otherwise), but the curvature's third
  // derivatives can still overflow on a nearly singular Newton matrix: then the row contributes
  // no curvature at this point (a Hessian approximation Ipopt can use) instead of NaN.
  if (!hess.allFinite()) {
    hess.setZero();
    ++sanitised_hessians_;
  }
}

}  // namespace drcmpc
