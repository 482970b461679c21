#include "worst_case.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

namespace drcmpc::oracle {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The relaxed problem at one multiplier: maximise h(q, r) = l^T q - lambda |V^T (alpha q + r - c)|^2
// over q in the simplex and r in (1 - alpha) times the simplex.
struct Relaxed {
  const WorstCaseInput& in;
  Eigen::MatrixXd V;  // K = V V^T (all non-negative eigen-directions)
  double s_max = 0.0;

  explicit Relaxed(const WorstCaseInput& input) : in(input) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(in.K);
    const Eigen::VectorXd s = es.eigenvalues().cwiseMax(0.0);
    V = es.eigenvectors() * s.cwiseSqrt().asDiagonal();
    s_max = s.maxCoeff();
  }
  Eigen::VectorXd p(const Eigen::VectorXd& q, const Eigen::VectorXd& r) const {
    return in.alpha * q + r;
  }
  double distance2(const Eigen::VectorXd& p) const {
    return (V.transpose() * (p - in.c)).squaredNorm();
  }
};

struct Point {
  Eigen::VectorXd q, r;
};

struct Solve {
  Point x;
  double objective = 0.0;  // l^T q
  double distance2 = 0.0;  // |p - c|_K^2
  double dual = kInf;      // h + Frank-Wolfe gap + lambda eps^2 >= W
};

Solve solveRelaxed(const Relaxed& R, double lambda, const Point& start, int& iterations) {
  const WorstCaseInput& in = R.in;
  const double a = in.alpha;
  const double L = std::max(2.0 * lambda * (a * a + 1.0) * R.s_max, 1e-300);
  const double tolerance = 1e-9 * std::max(1.0, in.l.cwiseAbs().maxCoeff());
  // w = V^T (p - c) is affine in the point, so the momentum's extrapolation carries over to it
  // and each iteration needs two products with V.
  auto embed = [&](const Point& x) -> Eigen::VectorXd {
    return R.V.transpose() * (R.p(x.q, x.r) - in.c);
  };
  auto value = [&](const Point& x, const Eigen::VectorXd& w) {
    return in.l.dot(x.q) - lambda * w.squaredNorm();
  };
  auto gradients = [&](const Eigen::VectorXd& w, Eigen::VectorXd& gq, Eigen::VectorXd& gr) {
    gr = (-2.0 * lambda) * (R.V * w);
    gq = in.l + a * gr;
  };
  // The Frank-Wolfe gap at x bounds how far h(x) is below the relaxed maximum.
  auto fwGap = [&](const Point& x, const Eigen::VectorXd& w) {
    Eigen::VectorXd gq, gr;
    gradients(w, gq, gr);
    return (gq.maxCoeff() - gq.dot(x.q)) + ((1.0 - a) * gr.maxCoeff() - gr.dot(x.r));
  };
  Point x = start, x_prev = start, y;
  Eigen::VectorXd w = embed(x), w_prev = w, w_y, gq, gr;
  double hx = value(x, w), t = 1.0, gap = fwGap(x, w);
  for (int k = 0; k < 400 && gap > tolerance; ++k) {
    ++iterations;
    const double t_next = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * t * t));
    const double beta = (t - 1.0) / t_next;
    y.q = x.q + beta * (x.q - x_prev.q);
    y.r = x.r + beta * (x.r - x_prev.r);
    w_y = w + beta * (w - w_prev);
    gradients(w_y, gq, gr);
    Point next{projectOntoScaledSimplex(y.q + gq / L, 1.0),
               projectOntoScaledSimplex(y.r + gr / L, 1.0 - a)};
    Eigen::VectorXd w_next = embed(next);
    double h_next = value(next, w_next);
    if (h_next < hx) {
      // Adaptive restart: momentum overshot; take a plain projected-gradient step from x instead.
      gradients(w, gq, gr);
      next = {projectOntoScaledSimplex(x.q + gq / L, 1.0),
              projectOntoScaledSimplex(x.r + gr / L, 1.0 - a)};
      w_next = embed(next);
      h_next = value(next, w_next);
      t = 1.0;
    } else {
      t = t_next;
    }
    x_prev = std::move(x);
    w_prev = std::move(w);
    x = std::move(next);
    w = std::move(w_next);
    hx = h_next;
    if (k % 10 == 9) gap = fwGap(x, w);
  }
  gap = fwGap(x, w);
  Solve s;
  s.objective = in.l.dot(x.q);
  s.distance2 = w.squaredNorm();
  s.dual = hx + std::max(gap, 0.0) + lambda * in.epsilon * in.epsilon;
  s.x = std::move(x);
  return s;
}

}  // namespace

double discreteCvar(const Eigen::VectorXd& l, const Eigen::VectorXd& p, double alpha) {
  std::vector<Eigen::Index> order(static_cast<size_t>(l.size()));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::sort(order.begin(), order.end(),
            [&](Eigen::Index i, Eigen::Index j) { return l[i] > l[j]; });
  double remaining = alpha, sum = 0.0;
  for (Eigen::Index j : order) {
    const double take = std::min(std::max(p[j], 0.0), remaining);
    sum += take * l[j];
    remaining -= take;
    if (remaining <= 0.0) break;
  }
  return sum / alpha;
}

Eigen::VectorXd projectOntoScaledSimplex(const Eigen::VectorXd& v, double total) {
  std::vector<double> u(v.data(), v.data() + v.size());
  std::sort(u.begin(), u.end(), std::greater<double>());
  double cumulative = 0.0, tau = 0.0;
  for (size_t j = 0; j < u.size(); ++j) {
    cumulative += u[j];
    const double candidate = (cumulative - total) / static_cast<double>(j + 1);
    if (u[j] - candidate > 0.0) tau = candidate;
  }
  return (v.array() - tau).cwiseMax(0.0).matrix();
}

WorstCaseResult worstCaseCvar(const WorstCaseInput& in) {
  const Eigen::Index m = in.l.size();
  WorstCaseResult out;
  out.lower = -kInf;
  out.upper = in.l.maxCoeff();
  const double eps2 = in.epsilon * in.epsilon;
  const Relaxed R(in);
  auto consider = [&](const Eigen::VectorXd& p) {
    const double d2 = (p - in.c).dot(in.K * (p - in.c));
    if (!(d2 <= eps2)) return;
    const double v = discreteCvar(in.l, p, in.alpha);
    if (v > out.lower) {
      out.lower = v;
      out.p = p;
      out.distance = std::sqrt(std::max(d2, 0.0));
    }
  };
  // The centre itself, when it is a distribution.
  if ((in.c.array() >= 0.0).all() && std::abs(in.c.sum() - 1.0) <= 1e-12) consider(in.c);
  const double range = out.upper - in.l.minCoeff();
  if (out.lower >= out.upper - 1e-12 || !(range > 0.0)) return out;

  Point start{Eigen::VectorXd::Constant(m, 1.0 / static_cast<double>(m)),
              Eigen::VectorXd::Constant(m, (1.0 - in.alpha) / static_cast<double>(m))};
  auto run = [&](double lambda) {
    Solve s = solveRelaxed(R, lambda, start, out.inner_iterations);
    start = s.x;
    out.upper = std::min(out.upper, s.dual);
    if (s.distance2 <= eps2) consider(R.p(s.x.q, s.x.r));
    return s;
  };
  // The boundary crossing of the segment from a feasible maximiser to an infeasible one.
  auto crossing = [&](const Solve& feasible, const Solve& infeasible) {
    const Eigen::VectorXd pb = R.p(feasible.x.q, feasible.x.r);
    const Eigen::VectorXd dp = R.p(infeasible.x.q, infeasible.x.r) - pb;
    const Eigen::VectorXd w0 = R.V.transpose() * (pb - in.c), w1 = R.V.transpose() * dp;
    const double A = w1.squaredNorm(), B = w0.dot(w1), C = w0.squaredNorm() - eps2;
    if (!(A > 0.0) || C > 0.0) return;
    const double theta = std::min(1.0, (-B + std::sqrt(std::max(B * B - A * C, 0.0))) / A);
    // A hair inside the boundary, so that rounding cannot put the point outside the ball.
    consider(pb + (theta * (1.0 - 1e-9)) * dp);
  };
  auto done = [&] { return out.upper - out.lower <= 1e-6; };

  double lambda = range / std::max(eps2, 1e-12);
  Solve s = run(lambda);
  Solve lo_s, hi_s;  // infeasible (small lambda), feasible (large lambda)
  double lo = 0.0, hi = 0.0;
  if (s.distance2 <= eps2) {
    hi = lambda;
    hi_s = s;
    for (int k = 0; k < 10 && !done(); ++k) {
      lambda /= 10.0;
      s = run(lambda);
      if (s.distance2 > eps2) {
        lo = lambda;
        lo_s = s;
        break;
      }
      hi = lambda;
      hi_s = s;
    }
  } else {
    lo = lambda;
    lo_s = s;
    for (int k = 0; k < 14 && !done(); ++k) {
      lambda *= 10.0;
      s = run(lambda);
      if (s.distance2 <= eps2) {
        hi = lambda;
        hi_s = s;
        break;
      }
      lo = lambda;
      lo_s = s;
    }
  }
  if (lo > 0.0 && hi > 0.0) {
    crossing(hi_s, lo_s);
    for (int k = 0; k < 40 && !done(); ++k) {
      lambda = std::sqrt(lo * hi);
      s = run(lambda);
      if (s.distance2 <= eps2) {
        hi = lambda;
        hi_s = s;
      } else {
        lo = lambda;
        lo_s = s;
      }
      crossing(hi_s, lo_s);
      if (hi / lo < 1.0 + 1e-5) break;
    }
  }
  return out;
}

}  // namespace drcmpc::oracle
