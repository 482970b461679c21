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

// Barrier schedule. A long step (x kTauGrowth) once the iterate is roughly centred keeps the
// Newton count low; the final tau is centred tightly because the multipliers (mu, dbound_dc)
// and the gap estimate are only as good as that centring.
constexpr double kTauGrowth = 20.0;
constexpr double kCentredDecrement = 0.5;
constexpr int kMaxNewtonSteps = 400;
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

  void solve(const Vec& c, const Vec& beta, const Mat& phi, S eps, S alpha, S tol,
             Outcome<S>& out);

 private:
  void setUp(const Vec& beta, const Mat& phi, S eps, S alpha);
  bool nullSpaceObjectiveVanishes() const;
  // Slacks of (t, g0, w, s) into the given buffers; false if not strictly feasible.
  bool slacks(S t, S g0, const Vec& w, S s, Vec& u, Vec& sa, Vec& se, S& cone) const;
  void assemble();
  void direction(S tau);
  S trueObjective() const;
  S lineSearch(S tau) const;
  void finish(S tau, Outcome<S>& out);
  // Upper bound on f(x) - B for the current x from self-concordance theory (valid for lambda < 1):
  // (nu + (lambda + sqrt(nu)) lambda / (1 - lambda)) / tau.
  S gapEstimate(S tau) const {
    const S lam = std::sqrt(lam2_);
    if (!(lam < S(0.5))) return std::numeric_limits<S>::infinity();
    return (nu_ + (lam + std::sqrt(nu_)) * lam / (1 - lam)) / tau;
  }

  const Vec* c_ = nullptr;
  const Mat* phi_ = nullptr;
  int m_ = 0, r_ = 0, k_ = 0, ny_ = 0, n_ = 0;
  bool cone_ = false;
  S eps_ = 0, alpha_ = 0, nu_ = 0;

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

  // Iterate and its slacks.
  S t_ = 0, g0_ = 0, s_ = 0, cone_slack_ = 0;
  Vec w_, u_, sa_, se_;
  // Trial point of the line search.
  Vec w_try_, u_try_, sa_try_, se_try_;

  Mat h_;
  Eigen::LDLT<Mat> ldlt_;
  Vec gphi_, hf_, hp_, d_, v_, ia_, ie_, dsum_, tmp_m_;
  Vec dgw_, du_, ad_, ed_;
  S a_ = 0, bq_ = 0, cq_ = 0;  // lambda(tau)^2 = tau^2 a + 2 tau bq + cq
  S lam2_ = 0;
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
  for (Vec* v : {&u_, &sa_, &se_, &u_try_, &sa_try_, &se_try_, &ia_, &ie_, &dsum_, &tmp_m_, &du_,
                 &ad_, &ed_})
    v->resize(m_);
  h_.resize(n_, n_);
  for (Vec* v : {&gphi_, &hf_, &hp_, &d_}) v->resize(n_);
  v_.resize(ny_);
  dgw_.setZero(r_ + 1);
  ad_.setZero();
  ed_.setZero();
}

template <typename S>
bool BarrierSolver<S>::nullSpaceObjectiveVanishes() const {
  // Without the norm term, moving (g0, w) along null(G) changes the objective and nothing else.
  const S scale = fy_.norm();
  return fy_.tail(r_ + 1 - k_).norm() <= S(1e-10) * scale;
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
void BarrierSolver<S>::assemble() {
  ia_ = sa_.cwiseInverse();
  ie_ = se_.cwiseInverse();
  dsum_ = ia_.cwiseAbs2() + ie_.cwiseAbs2();
  tmp_m_ = ia_.cwiseAbs2();

  h_.setZero();
  gphi_.setZero();
  h_(0, 0) = tmp_m_.sum();
  h_.block(1, 0, k_, 1).noalias() = -kmat_.transpose() * tmp_m_;
  h_.block(0, 1, 1, k_) = h_.block(1, 0, k_, 1).transpose();
  kd_.noalias() = dsum_.asDiagonal() * kmat_;
  h_.block(1, 1, k_, k_).noalias() = kmat_.transpose() * kd_;
  gphi_(0) = ia_.sum();
  tmp_m_ = ia_ + ie_;
  gphi_.segment(1, k_).noalias() = -kmat_.transpose() * tmp_m_;

  if (cone_) {
    // psi = -log(s^2 - ||w||^2) with w = W y, W = Q.bottomRows(r), W^T W = I - z z^T.
    v_.noalias() = q_.bottomRows(r_).transpose() * w_;
    const S iq = S(1) / cone_slack_;
    auto hyy = h_.block(1, 1, ny_, ny_);
    hyy.noalias() += (S(4) * iq * iq) * (v_ * v_.transpose());
    hyy.noalias() -= (S(2) * iq) * (z_ * z_.transpose());
    hyy.diagonal().array() += S(2) * iq;
    const int is = n_ - 1;
    h_.block(1, is, ny_, 1) = (-S(4) * s_ * iq * iq) * v_;
    h_.block(is, 1, 1, ny_) = h_.block(1, is, ny_, 1).transpose();
    h_(is, is) = S(2) * (s_ * s_ + w_.squaredNorm()) * iq * iq;
    gphi_.segment(1, ny_) += (S(2) * iq) * v_;
    gphi_(is) = -S(2) * s_ * iq;
  }

  ldlt_.compute(h_);
  hf_ = ldlt_.solve(fvec_);
  hp_ = ldlt_.solve(gphi_);
  a_ = fvec_.dot(hf_);
  bq_ = fvec_.dot(hp_);
  cq_ = gphi_.dot(hp_);
}

template <typename S>
void BarrierSolver<S>::direction(S tau) {
  // Solving for the two right-hand sides separately keeps the O(1) parts of the step exact;
  // tau * f + grad(phi) itself cancels to O(1) from terms of size tau.
  d_ = -(tau * hf_ + hp_);
  lam2_ = std::max(S(0), tau * tau * a_ + S(2) * tau * bq_ + cq_);
  dgw_.noalias() = q_.leftCols(ny_) * d_.segment(1, ny_);
  du_.noalias() = (*phi_) * dgw_.tail(r_);
  du_.array() += dgw_(0);
  ad_ = du_;
  ad_.array() -= d_(0);
  ed_ = du_;
}

template <typename S>
S BarrierSolver<S>::trueObjective() const {
  return -t_ + (g0_ + b_.dot(w_) + eps_ * w_.norm()) / alpha_;
}

template <typename S>
S BarrierSolver<S>::lineSearch(S tau) const {
  // Exact minimisation of the barrier function along d by safeguarded Newton in the step length:
  // the restriction of a self-concordant function to a line is self-concordant, so a handful of
  // O(m) iterations suffice, and it needs no logarithms.
  const S inf = std::numeric_limits<S>::infinity();
  S hi = inf;
  for (int j = 0; j < m_; ++j) {
    if (ad_(j) < 0) hi = std::min(hi, sa_(j) / -ad_(j));
    if (ed_(j) < 0) hi = std::min(hi, se_(j) / -ed_(j));
  }
  // Cone slack along the line: q(h) = q0 + 2 p1 h + p2 h^2.
  S p1 = 0, p2 = 0, ds = 0;
  if (cone_) {
    ds = d_(n_ - 1);
    const auto dw = dgw_.tail(r_);
    p1 = s_ * ds - w_.dot(dw);
    p2 = ds * ds - dw.squaredNorm();
    // Smallest positive root of q, computed without cancellation.
    const S disc = p1 * p1 - p2 * cone_slack_;
    if (disc >= 0) {
      const S sq = std::sqrt(disc);
      const S qq = p1 >= 0 ? -(p1 + sq) : -(p1 - sq);
      for (const S root : {qq != 0 ? qq / p2 : inf, qq != 0 ? cone_slack_ / qq : inf})
        if (root > 0) hi = std::min(hi, root);
    }
    if (ds < 0) hi = std::min(hi, s_ / -ds);
  }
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
      const S q = cone_slack_ + h * (S(2) * p1 + h * p2);
      const S dq = S(2) * (p1 + h * p2);
      g -= dq / q;
      hess += (dq * dq - S(2) * p2 * q) / (q * q);
    }
  };
  // A recession direction (the unbounded case) has no upper limit; a long finite cap lets the
  // objective run below c_min within a few steps.
  if (!(hi < inf)) hi = S(1e4);
  S lo = 0, h = 0;
  for (int it = 0; it < 12; ++it) {
    S g, hess;
    derivatives(h, g, hess);
    if (g < 0) lo = h; else hi = h;
    // One-dimensional Newton decrement small: h is the minimiser to far below rounding of x.
    if (g * g <= S(1e-12) * hess) break;
    S next = h - g / hess;
    if (!(next > lo && next < hi)) next = lo + S(0.5) * (hi - lo);
    h = next;
  }
  return h > 0 ? h : S(1);
}

template <typename S>
void BarrierSolver<S>::finish(S tau, Outcome<S>& out) {
  out.bound = trueObjective();
  out.gap = gapEstimate(tau);
  out.t = t_;
  out.g0 = g0_;
  out.w = w_;
  // Multipliers corrected by the pending Newton step satisfy the dual stationarity conditions
  // exactly (sum y = 1, sum (y + z) = 1/alpha), rather than only on the central path.
  out.dbound_dc.resize(m_);
  out.mu.resize(m_);
  for (int j = 0; j < m_; ++j) {
    const S y = (1 - ad_(j) / sa_(j)) / (tau * sa_(j));
    const S z = (1 - ed_(j) / se_(j)) / (tau * se_(j));
    out.dbound_dc(j) = y;
    out.mu(j) = alpha_ * (y + z);
  }
}

template <typename S>
void BarrierSolver<S>::solve(const Vec& c, const Vec& beta, const Mat& phi, S eps, S alpha, S tol,
                             Outcome<S>& out) {
  c_ = &c;
  phi_ = &phi;
  setUp(beta, phi, eps, alpha);
  out.iterations = 0;
  out.converged = false;
  out.bounded = true;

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

  // Every distribution's CVaR is at least min_j c_j, so if the dual is feasible B >= c_min, and
  // a feasible point below c_min proves the dual empty, i.e. B = -inf. The margin only absorbs
  // rounding in evaluating the objective.
  const S c_min = c.minCoeff();
  const S c_scale = c.cwiseAbs().maxCoeff();
  const S f0 = -t_ + (g0_ + eps * s_) / alpha;
  // tau such that the central gap nu / tau matches the known gap of the start, f0 - B <= f0 - c_min.
  S tau = nu_ / (f0 - c_min);
  // The margin over nu / tol leaves room for the centring term of the gap estimate.
  const S tau_final = S(1.05) * nu_ / tol;

  for (;;) {
    assemble();
    if (ldlt_.info() != Eigen::Success) break;
    direction(tau);
#ifdef CB_DEBUG
    fprintf(stderr, "it=%d tau=%.3e lam2=%.3e f=%.15f a=%.3e bq=%.3e cq=%.3e\n", out.iterations, (double)tau, (double)lam2_, (double)trueObjective(), (double)(tau*tau*a_), (double)(2*tau*bq_), (double)cq_);
#endif
    if (tau >= tau_final && gapEstimate(tau) <= tol) {
      out.converged = true;
      break;
    }
    if (lam2_ <= S(kCentredDecrement * kCentredDecrement) && tau < tau_final) {
      tau = std::min(tau * S(kTauGrowth), tau_final);
      direction(tau);
    }
    if (out.iterations >= kMaxNewtonSteps) break;

    S h = lineSearch(tau);
    bool accepted = false;
    S s_try = s_, cone_try = 0;
    const int is = n_ - 1;
    for (int bt = 0; bt < kMaxBacktracks && h > 0; ++bt, h *= S(0.5)) {
      w_try_ = w_ + h * dgw_.tail(r_);
      s_try = cone_ ? s_ + h * d_(is) : s_;
      if (slacks(t_ + h * d_(0), g0_ + h * dgw_(0), w_try_, s_try, u_try_, sa_try_, se_try_,
                 cone_try)) {
        accepted = true;
        break;
      }
    }
    if (!accepted) break;  // rounding stall: the current point is still feasible

    t_ += h * d_(0);
    g0_ += h * dgw_(0);
    w_.swap(w_try_);
    s_ = s_try;
    cone_slack_ = cone_try;
    u_.swap(u_try_);
    sa_.swap(sa_try_);
    se_.swap(se_try_);
    ++out.iterations;

    const S f = trueObjective();
    const S magnitude =
        std::abs(t_) + (std::abs(g0_) + std::abs(b_.dot(w_)) + eps * w_.norm()) / alpha + c_scale;
    if (f < c_min - S(1e-9) * magnitude) {
      unbounded();
      return;
    }
  }
  finish(tau, out);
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
  if (!(alpha > 0 && alpha < 1)) throw std::invalid_argument("discreteCvar: alpha must lie in (0,1)");
  if (!c.allFinite() || !mu.allFinite()) throw std::invalid_argument("discreteCvar: non-finite data");
  const double total = mu.sum();
  if (mu.minCoeff() < -1e-8 || std::abs(total - 1) > 1e-8)
    throw std::invalid_argument("discreteCvar: mu is not a probability vector");

  // The tail mean: walk the values from the worst down until alpha of the mass is used.
  std::vector<Eigen::Index> order(static_cast<size_t>(m));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return c(a) > c(b); });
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
