#include "core/risk/certified_bound.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace drcmpc {
namespace {

// Dual steps stop short of the boundary by this fraction so the multipliers stay positive.
constexpr double kStepFraction = 0.99;
static double kTauGrowth = getenv("TG") ? atof(getenv("TG")) : 20.0;
static double kCentredDecrement = getenv("CD") ? atof(getenv("CD")) : 0.5;
static double kFinalDecrement = getenv("FD") ? atof(getenv("FD")) : 0.1;
static double kMetricSafeguard = getenv("KS") ? atof(getenv("KS")) : 100.0;
constexpr int kMaxNewtonSteps = 200;
constexpr int kMaxBacktracks = 60;

template <typename S>
struct Outcome {
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  S bound = 0;
  S gap = 0;
  bool bounded = true;
  bool converged = false;
  int iterations = 0;
  S t = 0, g0 = 0;
  Vec w, mu, dbound_dc;
};

// Two phases on the same Newton system:
//  1. Mehrotra predictor-corrector, primal-dual on the 2m linear rows (the cone keeps its primal
//     barrier at the current complementarity), from a strictly feasible primal start. Primal-dual
//     centring is far less nonlinear than the primal barrier's, so the long steps that make this
//     fast (~15-25 iterations) do not stall the way pure barrier re-centring does for large m.
//  2. Primal barrier Newton steps until the self-concordance bound certifies
//     f(x) - B <= tolerance. Its Newton decrement lambda(tau) is a quadratic in tau for a fixed x,
//     so the certificate is optimised over tau at no cost, and usually holds at once.
// The primal iterate is strictly feasible throughout, so its objective is always an upper bound.
//
// Newton's method works on y = Q^T (g0, w), where the first k columns of the orthogonal Q span
// the row space of G = [1 Phi]. Directions in the null space of G (there is always one when Phi
// is square: the constant function is then in its span) leave every linear slack unchanged and
// are curved only by the cone barrier. In (g0, w) coordinates the ~1/slack^2 curvature of the
// nearly active rows would swamp that O(1) information by rounding; in y coordinates the null
// block never sees it. Templated on the scalar so that the double result can be checked against
// the same algorithm in extended precision.
template <typename S>
class BarrierSolver {
 public:
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;

  void solve(const Vec& c, const Vec& beta, const Mat& phi, S eps, S alpha, S tol, Outcome<S>& out);

 private:
  void setUp(const Vec& beta, const Mat& phi, S eps, S alpha);
  bool nullSpaceObjectiveVanishes() const;
  // Slacks of (t, g0, w, s) into the given buffers; false if not strictly feasible.
  bool slacks(S t, S g0, const Vec& w, S s, Vec& u, Vec& sa, Vec& se, S& cone) const;
  // Newton matrix with weights wa, we on the a- and e-rows plus the cone barrier's Hessian;
  // factors it and solves for the objective (hf_) and the barrier gradient (hp_).
  void assemble(const Vec& wa, const Vec& we);
  // Slack changes of the direction d_.
  void mapDirection();
  S maxPrimalStep() const;
  S maxDualStep(const Vec& dya, const Vec& dye) const;
  // Moves the primal iterate by h d_, halving h if rounding breaks strict feasibility.
  bool takePrimalStep(S h);
  S lineSearch(S tau) const;
  S trueObjective() const;
  bool provesUnbounded() const;
  // Multipliers from the primal Newton step at tau into out.mu / out.dbound_dc, and the duality
  // gap they certify (infinite if they are not dual feasible).
  S certify(S tau, Outcome<S>& out);
  S tailMean(const Vec& mu) const;
  S decrementSquared(S tau) const {
    return std::max(S(0), tau * tau * a_ + S(2) * tau * bq_ + cq_);
  }

  const Vec* c_ = nullptr;
  const Vec* beta_ = nullptr;
  const Mat* phi_ = nullptr;
  std::vector<int> order_;  // samples by decreasing loss
  Vec mu_cert_, tmp_r_;
  S phi_norm_beta_ = 0;
  int m_ = 0, r_ = 0, k_ = 0, ny_ = 0, n_ = 0;
  bool cone_ = false;
  S eps_ = 0, alpha_ = 0, nu_ = 0, c_min_ = 0, c_scale_ = 0;

  Mat gt_;  // [1 Phi]^T, (r+1) x m
  Eigen::ColPivHouseholderQR<Mat> qr_;
  Mat q_;         // (r+1) x (r+1)
  Vec qwork_;     // Householder workspace
  Mat kmat_;      // G Q restricted to the row space, m x k
  Mat kd_;        // diag(.) * kmat_
  Vec b_;         // Phi^T beta
  Vec fgw_, fy_;  // objective on (g0, w) and on y
  Vec fvec_;      // objective on the Newton variables (t, y, [s])
  Vec z_;         // Q^T e_0: g0 in y coordinates

  // Primal iterate and its slacks; dual iterate of the linear rows.
  S t_ = 0, g0_ = 0, s_ = 0, cone_slack_ = 0;
  Vec w_, u_, sa_, se_, ya_, ye_;
  // Trial point of a step.
  Vec w_try_, u_try_, sa_try_, se_try_;

  Mat h_;
  Eigen::LDLT<Mat> ldlt_;
  Vec gphi_, hf_, hp_, hc_, rhs_, d_, v_, wa_, we_, tmp_m_;
  Vec dgw_, du_, ad_, ed_;
  S p1_ = 0, p2_ = 0;
  S omega_ = 0;        // multiplier of sqrt(s^2 - ||w||^2) >= 0 (barrier weight 2)
  S cone_weight_ = 1;  // scale of the cone block in the metric  // cone slack along d_: q(h) = q +
                       // 2 p1 h + p2 h^2
  Vec ad_aff_, ed_aff_, dya_, dye_, dya_aff_, dye_aff_, ra_, re_;
  S a_ = 0, bq_ = 0, cq_ = 0;  // primal decrement: lambda(tau)^2 = tau^2 a + 2 tau bq + cq
};

template <typename S>
void BarrierSolver<S>::setUp(const Vec& beta, const Mat& phi, S eps, S alpha) {
  m_ = static_cast<int>(phi.rows());
  r_ = static_cast<int>(phi.cols());
  eps_ = eps;
  alpha_ = alpha;
  cone_ = eps > 0;

  gt_.resize(r_ + 1, m_);
  gt_.row(0).setOnes();
  gt_.bottomRows(r_) = phi.transpose();
  // Only exact (rounding-level) dependence is treated as null: zeroing a genuinely small column
  // would drop gradient terms of size |column| / slack, which are not small near the optimum.
  qr_.setThreshold(S(64) * std::numeric_limits<S>::epsilon() * S(std::max(m_, r_ + 1)));
  qr_.compute(gt_);
  k_ = static_cast<int>(qr_.rank());
  q_.resize(r_ + 1, r_ + 1);
  qwork_.resize(r_ + 1);
  qr_.householderQ().evalTo(q_, qwork_);

  b_.resize(r_);
  b_.noalias() = phi.transpose() * beta;
  fgw_.resize(r_ + 1);
  fgw_(0) = S(1) / alpha;
  fgw_.tail(r_) = b_ / alpha;
  fy_.resize(r_ + 1);
  fy_.noalias() = q_.transpose() * fgw_;

  ny_ = cone_ ? r_ + 1 : k_;
  n_ = 1 + ny_ + (cone_ ? 1 : 0);
  nu_ = S(2 * m_ + (cone_ ? 2 : 0));

  kmat_.resize(m_, k_);
  kmat_.noalias() = gt_.transpose() * q_.leftCols(k_);
  kd_.resize(m_, k_);
  fvec_.resize(n_);
  fvec_(0) = S(-1);
  fvec_.segment(1, ny_) = fy_.head(ny_);
  if (cone_) fvec_(n_ - 1) = eps / alpha;
  z_.resize(ny_);
  z_ = q_.row(0).head(ny_).transpose();

  w_.resize(r_);
  w_try_.resize(r_);
  for (Vec* v : {&u_,   &sa_,  &se_,      &ya_,      &ye_, &u_try_, &sa_try_, &se_try_,
                 &wa_,  &we_,  &tmp_m_,   &du_,      &ad_, &ed_,    &ad_aff_, &ed_aff_,
                 &dya_, &dye_, &dya_aff_, &dye_aff_, &ra_, &re_})
    v->setZero(m_);
  h_.resize(n_, n_);
  for (Vec* v : {&gphi_, &hf_, &hp_, &hc_, &rhs_, &d_}) v->setZero(n_);
  v_.resize(ny_);
  dgw_.setZero(r_ + 1);
}

template <typename S>
bool BarrierSolver<S>::nullSpaceObjectiveVanishes() const {
  // Without the norm term, moving (g0, w) along null(G) changes the objective and nothing else.
  return fy_.tail(r_ + 1 - k_).norm() <= S(1e-10) * fy_.norm();
}

template <typename S>
bool BarrierSolver<S>::slacks(S t, S g0, const Vec& w, S s, Vec& u, Vec& sa, Vec& se,
                              S& cone) const {
  u.noalias() = (*phi_) * w;
  u.array() += g0;
  sa = u - *c_;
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

template <typename S>
void BarrierSolver<S>::assemble(const Vec& wa, const Vec& we) {
  h_.setZero();
  gphi_.setZero();
  h_(0, 0) = wa.sum();
  h_.block(1, 0, k_, 1).noalias() = -kmat_.transpose() * wa;
  h_.block(0, 1, 1, k_) = h_.block(1, 0, k_, 1).transpose();
  tmp_m_ = wa + we;
  kd_.noalias() = tmp_m_.asDiagonal() * kmat_;
  h_.block(1, 1, k_, k_).noalias() = kmat_.transpose() * kd_;
  gphi_(0) = sa_.cwiseInverse().sum();
  tmp_m_ = sa_.cwiseInverse() + se_.cwiseInverse();
  gphi_.segment(1, k_).noalias() = -kmat_.transpose() * tmp_m_;

  if (cone_) {
    // psi = -log(s^2 - ||w||^2) with w = W y, W = Q.bottomRows(r), W^T W = I - z z^T.
    v_.noalias() = q_.bottomRows(r_).transpose() * w_;
    const S iq = S(1) / cone_slack_;
    // The metric may scale the cone block (primal-dual weighting); the gradient is the barrier's.
    const S hq = cone_weight_ * iq;
    auto hyy = h_.block(1, 1, ny_, ny_);
    hyy.noalias() += (S(4) * hq * iq) * (v_ * v_.transpose());
    hyy.noalias() -= (S(2) * hq) * (z_ * z_.transpose());
    hyy.diagonal().array() += S(2) * hq;
    const int is = n_ - 1;
    h_.block(1, is, ny_, 1) = (-S(4) * s_ * hq * iq) * v_;
    h_.block(is, 1, 1, ny_) = h_.block(1, is, ny_, 1).transpose();
    h_(is, is) = S(2) * (s_ * s_ + w_.squaredNorm()) * hq * iq;
    gphi_.segment(1, ny_) += (S(2) * iq) * v_;
    gphi_(is) = -S(2) * s_ * iq;
  }

  ldlt_.compute(h_);
  // Solving for the objective and the barrier gradient separately keeps the O(1) parts of a step
  // exact: tau * f + grad(phi) cancels to O(1) from terms of size tau.
  hf_ = ldlt_.solve(fvec_);
  hp_ = ldlt_.solve(gphi_);
  a_ = fvec_.dot(hf_);
  bq_ = fvec_.dot(hp_);
  cq_ = gphi_.dot(hp_);
}

template <typename S>
void BarrierSolver<S>::mapDirection() {
  dgw_.noalias() = q_.leftCols(ny_) * d_.segment(1, ny_);
  du_.noalias() = (*phi_) * dgw_.tail(r_);
  du_.array() += dgw_(0);
  ad_ = du_;
  ad_.array() -= d_(0);
  ed_ = du_;
  if (cone_) {
    const S ds = d_(n_ - 1);
    const auto dw = dgw_.tail(r_);
    p1_ = s_ * ds - w_.dot(dw);
    p2_ = ds * ds - dw.squaredNorm();
  }
}

template <typename S>
S BarrierSolver<S>::maxPrimalStep() const {
  const S inf = std::numeric_limits<S>::infinity();
  S hi = inf;
  for (int j = 0; j < m_; ++j) {
    if (ad_(j) < 0) hi = std::min(hi, sa_(j) / -ad_(j));
    if (ed_(j) < 0) hi = std::min(hi, se_(j) / -ed_(j));
  }
  if (cone_) {
    // Smallest positive root of q(h), computed without cancellation.
    const S disc = p1_ * p1_ - p2_ * cone_slack_;
    if (disc >= 0) {
      const S sq = std::sqrt(disc);
      const S qq = p1_ >= 0 ? -(p1_ + sq) : -(p1_ - sq);
      if (qq != 0) {
        for (const S root : {qq / p2_, cone_slack_ / qq})
          if (root > 0) hi = std::min(hi, root);
      }
    }
    const S ds = d_(n_ - 1);
    if (ds < 0) hi = std::min(hi, s_ / -ds);
  }
  return hi;
}

template <typename S>
S BarrierSolver<S>::maxDualStep(const Vec& dya, const Vec& dye) const {
  S hi = std::numeric_limits<S>::infinity();
  for (int j = 0; j < m_; ++j) {
    if (dya(j) < 0) hi = std::min(hi, ya_(j) / -dya(j));
    if (dye(j) < 0) hi = std::min(hi, ye_(j) / -dye(j));
  }
  return hi;
}

template <typename S>
bool BarrierSolver<S>::takePrimalStep(S h) {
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

template <typename S>
S BarrierSolver<S>::lineSearch(S tau) const {
  // Exact minimisation of the barrier function along d by safeguarded Newton in the step length:
  // the restriction of a self-concordant function to a line is self-concordant, so a handful of
  // O(m) iterations suffice, and it needs no logarithms.
  S hi = maxPrimalStep();
  const S ft = tau * fvec_.dot(d_);
  auto derivatives = [&](S h, S& g, S& hess) {
    g = ft;
    hess = 0;
    for (int j = 0; j < m_; ++j) {
      const S ra = ad_(j) / (sa_(j) + h * ad_(j));
      const S re = ed_(j) / (se_(j) + h * ed_(j));
      g -= ra + re;
      hess += ra * ra + re * re;
    }
    if (cone_) {
      const S q = cone_slack_ + h * (S(2) * p1_ + h * p2_);
      const S dq = S(2) * (p1_ + h * p2_);
      g -= dq / q;
      hess += (dq * dq - S(2) * p2_ * q) / (q * q);
    }
  };
  // A recession direction (the unbounded case) has no upper limit; a long finite cap lets the
  // objective run below c_min within a few steps.
  if (!(hi < std::numeric_limits<S>::infinity())) hi = S(1e4);
  S lo = 0, h = 0;
  for (int it = 0; it < 12; ++it) {
    S g, hess;
    derivatives(h, g, hess);
    if (g < 0)
      lo = h;
    else
      hi = h;
    // One-dimensional Newton decrement small: h is the minimiser to far below rounding of x.
    if (g * g <= S(1e-12) * hess) break;
    S next = h - g / hess;
    if (!(next > lo && next < hi)) next = lo + S(0.5) * (hi - lo);
    h = next;
  }
  return h > 0 ? h : S(1);
}

template <typename S>
S BarrierSolver<S>::trueObjective() const {
  return -t_ + (g0_ + b_.dot(w_) + eps_ * w_.norm()) / alpha_;
}

template <typename S>
bool BarrierSolver<S>::provesUnbounded() const {
  // Every distribution's CVaR is at least min_j c_j, so if the dual is feasible then B >= c_min,
  // and a feasible point below c_min proves the dual empty, i.e. B = -inf. The margin only
  // absorbs rounding in evaluating the objective.
  const S magnitude =
      std::abs(t_) + (std::abs(g0_) + std::abs(b_.dot(w_)) + eps_ * w_.norm()) / alpha_ + c_scale_;
  return trueObjective() < c_min_ - S(1e-9) * magnitude;
}

template <typename S>
S BarrierSolver<S>::certify(S tau, Outcome<S>& out) {
  // Primal Newton direction at tau: the multipliers it corrects satisfy stationarity exactly
  // (sum y = 1, sum (y + z) = 1/alpha, cone dual from the linearised cone gradient), and the
  // first-order correction cancels the rounding error of tiny slacks.
  wa_ = sa_.cwiseInverse().cwiseAbs2();
  we_ = se_.cwiseInverse().cwiseAbs2();
  cone_weight_ = 1;
  assemble(wa_, we_);
  if (ldlt_.info() != Eigen::Success) return std::numeric_limits<S>::infinity();
  d_ = -(tau * hf_ + hp_);
  mapDirection();
  out.dbound_dc.resize(m_);
  out.mu.resize(m_);
  for (int j = 0; j < m_; ++j) {
    const S y = (1 - ad_(j) / sa_(j)) / (tau * sa_(j));
    const S z = (1 - ed_(j) / se_(j)) / (tau * se_(j));
    out.dbound_dc(j) = y;
    out.mu(j) = alpha_ * (y + z);
  }
  // Weak duality: any mu in the simplex and the ball gives B >= CVaR^mu(c), so
  // f(x) - CVaR^mu(c) bounds the error of the feasible x, whatever produced it.
  mu_cert_ = out.mu.cwiseMax(S(0));
  const S total = mu_cert_.sum();
  if (!(total > 0)) return std::numeric_limits<S>::infinity();
  mu_cert_ /= total;
  tmp_r_.noalias() = phi_->transpose() * (mu_cert_ - *beta_);
  const S radius = tmp_r_.norm();
  // The multipliers lie strictly inside the ball on the central path; only rounding can push
  // them out, by about the rounding of the product itself.
  const S rounding =
      S(64) * std::numeric_limits<S>::epsilon() * (phi_->transpose() * mu_cert_).norm() +
      phi_norm_beta_;
  if (radius > eps_ + rounding) return std::numeric_limits<S>::infinity();
  return trueObjective() - tailMean(mu_cert_);
}

template <typename S>
S BarrierSolver<S>::tailMean(const Vec& mu) const {
  S remaining = alpha_, tail = 0;
  for (const int j : order_) {
    const S take = std::min(mu(j), remaining);
    tail += take * (*c_)(j);
    remaining -= take;
    if (remaining <= 0) break;
  }
  return tail / alpha_;
}

template <typename S>
void BarrierSolver<S>::solve(const Vec& c, const Vec& beta, const Mat& phi, S eps, S alpha, S tol,
                             Outcome<S>& out) {
  c_ = &c;
  beta_ = &beta;
  phi_ = &phi;
  setUp(beta, phi, eps, alpha);
  c_min_ = c.minCoeff();
  c_scale_ = c.cwiseAbs().maxCoeff();
  order_.resize(static_cast<size_t>(m_));
  std::iota(order_.begin(), order_.end(), 0);
  std::sort(order_.begin(), order_.end(), [&](int i, int j) { return c(i) > c(j); });
  tmp_r_.resize(r_);
  phi_norm_beta_ = S(64) * std::numeric_limits<S>::epsilon() * b_.norm();
  out.iterations = 0;
  out.converged = false;
  out.bounded = true;
  out.gap = std::numeric_limits<S>::infinity();

  auto unbounded = [&]() {
    out.bounded = false;
    out.converged = true;
    out.bound = -std::numeric_limits<S>::infinity();
    out.gap = 0;
    out.t = t_;
    out.g0 = g0_;
    out.w = w_;
    out.mu.resize(0);
    out.dbound_dc.resize(0);
  };

  t_ = 0;
  g0_ = std::max(c.maxCoeff(), S(0)) + 1;
  w_.setZero();
  s_ = 1;
  if (!cone_ && !nullSpaceObjectiveVanishes()) {
    unbounded();
    return;
  }
  slacks(t_, g0_, w_, s_, u_, sa_, se_, cone_slack_);

  const S f0 = -t_ + (g0_ + eps * s_) / alpha;
  // tau such that the central gap nu / tau matches the known gap of the start, f0 - B <= f0 -
  // c_min.
  S tau = nu_ / (f0 - c_min_);
  // The margin over nu / tol leaves room for the off-centre part of the final gap.
  const S tau_final = S(1.05) * nu_ / tol;
  ya_ = (tau * sa_).cwiseInverse();
  ye_ = (tau * se_).cwiseInverse();
  omega_ = cone_ ? S(2) / (tau * std::sqrt(cone_slack_)) : S(0);
  const S kappa = S(kMetricSafeguard);

  for (;;) {
    // Primal-dual metric: the barrier Hessian with 1/s^2 replaced by tau y / s, kept within a
    // factor kappa of it so the step stays a good descent direction for the barrier.
    for (int j = 0; j < m_; ++j) {
      const S pa = S(1) / (sa_(j) * sa_(j)), pe = S(1) / (se_(j) * se_(j));
      wa_(j) = std::clamp(tau * ya_(j) / sa_(j), pa / kappa, pa * kappa);
      we_(j) = std::clamp(tau * ye_(j) / se_(j), pe / kappa, pe * kappa);
    }
    // The cone treated as the concave constraint g = sqrt(s^2 - ||w||^2) >= 0 with barrier
    // weight 2: its primal-dual metric is the barrier Hessian times tau omega g / 2.
    if (cone_)
      cone_weight_ = std::clamp(tau * omega_ * std::sqrt(cone_slack_) / 2, 1 / kappa, kappa);
    assemble(wa_, we_);
    if (ldlt_.info() != Eigen::Success) break;
    d_ = -(tau * hf_ + hp_);
    const S lam2 = decrementSquared(tau);
#ifdef CB_DEBUG
    fprintf(stderr, "it=%d tau=%.3e lam2=%.3e f=%.15f\n", out.iterations, (double)tau, (double)lam2,
            (double)trueObjective());
#endif
    if (lam2 <= S(kCentredDecrement * kCentredDecrement) && tau < tau_final) {
      tau = std::min(tau * S(kTauGrowth), tau_final);
      continue;
    }
    if (tau >= tau_final && lam2 <= S(kFinalDecrement * kFinalDecrement)) {
      out.gap = certify(tau, out);
      if (out.gap <= tol) {
        out.converged = true;
        break;
      }
      // Not yet certified: continue with the primal Newton step just computed.
    } else {
      mapDirection();
    }
    if (out.iterations >= kMaxNewtonSteps) break;
    static int ls_mode = getenv("LS") ? atoi(getenv("LS")) : 0;
    const S h = ls_mode == 0 ? lineSearch(tau) : std::min(S(1), S(0.99) * maxPrimalStep());
    // Dual step of the primal-dual linearisation of s y = 1/tau.
    dya_ = (ya_.cwiseProduct(ad_) - (S(1) / tau) * Vec::Ones(m_)).cwiseQuotient(-sa_) - ya_;
    dye_ = (ye_.cwiseProduct(ed_) - (S(1) / tau) * Vec::Ones(m_)).cwiseQuotient(-se_) - ye_;
    S domega = 0;
    S hd = std::min(S(1), S(kStepFraction) * maxDualStep(dya_, dye_));
    if (cone_) {
      const S g = std::sqrt(cone_slack_);
      domega = (S(2) / tau - g * omega_ - omega_ * p1_ / g) / g;
      if (domega < 0) hd = std::min(hd, S(kStepFraction) * omega_ / -domega);
    }
#ifdef CB_DEBUG
    {
      Vec ra = tau * ya_.cwiseProduct(sa_), re = tau * ye_.cwiseProduct(se_);
      fprintf(stderr,
              "   h=%.3e hmax=%.3e hd=%.3e tys in [%.2e, %.2e] [%.2e, %.2e] cone_w=%.3e q=%.3e\n",
              (double)h, (double)maxPrimalStep(), (double)hd, (double)ra.minCoeff(),
              (double)ra.maxCoeff(), (double)re.minCoeff(), (double)re.maxCoeff(),
              (double)cone_weight_, (double)cone_slack_);
    }
#endif
    if (!takePrimalStep(h)) break;  // rounding stall: x is still feasible
    ya_ += hd * dya_;
    ye_ += hd * dye_;
    omega_ += hd * domega;
    ++out.iterations;
    if (provesUnbounded()) {
      unbounded();
      return;
    }
  }
  if (!out.converged) out.gap = certify(tau, out);
  out.bound = trueObjective();
  out.t = t_;
  out.g0 = g0_;
  out.w = w_;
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
  BarrierSolver<double> solver;
  Outcome<double> outcome;
};

CertifiedBoundSolver::CertifiedBoundSolver() : impl_(std::make_unique<Impl>()) {}
CertifiedBoundSolver::~CertifiedBoundSolver() = default;
CertifiedBoundSolver::CertifiedBoundSolver(CertifiedBoundSolver&&) noexcept = default;
CertifiedBoundSolver& CertifiedBoundSolver::operator=(CertifiedBoundSolver&&) noexcept = default;

void CertifiedBoundSolver::solve(const CertifiedBoundInput& in, double tolerance,
                                 CertifiedBoundResult& out) {
  validate(in, tolerance);
  Outcome<double>& o = impl_->outcome;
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
