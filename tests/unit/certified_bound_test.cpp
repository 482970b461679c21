// The certified DR-CVaR bound checked against computations that share nothing with the solver:
// the closed forms at the two ends of the radius (a point ball, a ball holding the whole simplex),
// a brute-force search of the dual over a grid of the simplex, weak duality with the returned
// distribution, direct evaluation of the objective and constraints at the returned point, and
// finite differences of the bound.
#include "core/risk/certified_bound.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "certificate_instances.h"

namespace drcmpc {
namespace {

using namespace test;

constexpr double kInf = std::numeric_limits<double>::infinity();

// The primal objective, evaluated from its definition.
double objective(const CertifiedBoundInput& in, double t, double g0, const Eigen::VectorXd& w) {
  return -t + (g0 + in.beta.dot(in.phi * w) + in.epsilon * w.norm()) / in.alpha;
}

// Most negative constraint slack: min_j min(g0 + Phi_j w - c_j - t, g0 + Phi_j w).
double worstSlack(const CertifiedBoundInput& in, double t, double g0, const Eigen::VectorXd& w) {
  const Eigen::VectorXd f = (in.phi * w).array() + g0;
  return std::min((f - in.c).minCoeff() - t, f.minCoeff());
}

// Three samples 0.3-1 m apart with Cholesky features (length scale 0.5); K_jj = 1, so every row
// of Phi has unit norm.
Eigen::MatrixXd threeSamples() {
  Eigen::MatrixXd p(3, 2);
  p << 0.0, 0.0, 0.6, 0.1, 0.2, 0.7;
  return p;
}

TEST(CertifiedBound, DiscreteCvarHandExample) {
  const Eigen::Vector4d c(1.0, -2.0, 3.0, 0.0), mu(0.1, 0.4, 0.2, 0.3);
  // Sorted from the worst: 3 (mass 0.2), 1 (0.1), 0 (0.3), -2 (0.4).
  // alpha = 0.25: 0.2 at 3 and 0.05 at 1:            (0.6 + 0.05) / 0.25 = 2.6.
  // alpha = 0.5:  0.2 at 3, 0.1 at 1, 0.2 at 0:      (0.6 + 0.1 + 0) / 0.5 = 1.4.
  // alpha = 0.9:  all but 0.1 of the mass at -2:     (0.6 + 0.1 + 0 - 0.6) / 0.9 = 0.1 / 0.9.
  EXPECT_NEAR(discreteCvar(c, mu, 0.25), 2.6, 1e-12);
  EXPECT_NEAR(discreteCvar(c, mu, 0.5), 1.4, 1e-12);
  EXPECT_NEAR(discreteCvar(c, mu, 0.9), 0.1 / 0.9, 1e-12);
}

TEST(CertifiedBound, DiscreteCvarMatchesItsVariationalDefinition) {
  // min_t [-t + (1/alpha) sum_j mu_j (c_j + t)_+] is piecewise linear and convex in t, so its
  // minimum is at one of the kinks t = -c_j: evaluating all of them is exact.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const int m = 1 + trial % 12;
    Eigen::VectorXd c(m), mu(m);
    for (int j = 0; j < m; ++j) {
      c(j) = -20.0 + 20.5 * u(rng);
      mu(j) = (trial % 3 == 0 && j % 2 == 1) ? 0.0 : u(rng);
    }
    if (mu.sum() == 0) mu(0) = 1;
    mu /= mu.sum();
    const double alpha = 0.01 + 0.98 * u(rng);
    double best = kInf;
    for (int k = 0; k < m; ++k) {
      const double t = -c(k);
      best = std::min(best, -t + (mu.array() * (c.array() + t).max(0.0)).sum() / alpha);
    }
    EXPECT_NEAR(discreteCvar(c, mu, alpha), best, 1e-11 * (1 + std::abs(best)));
  }
}

TEST(CertifiedBound, DiscreteCvarRejectsInvalidInput) {
  const Eigen::Vector3d c(1.0, 2.0, 3.0), mu(0.5, 0.3, 0.2);
  EXPECT_THROW(discreteCvar(c, Eigen::Vector2d(0.5, 0.5), 0.1), std::invalid_argument);
  EXPECT_THROW(discreteCvar(c, mu, 0.0), std::invalid_argument);
  EXPECT_THROW(discreteCvar(c, mu, 1.0), std::invalid_argument);
  EXPECT_THROW(discreteCvar(c, Eigen::Vector3d(0.5, 0.3, 0.3), 0.1), std::invalid_argument);
  EXPECT_THROW(discreteCvar(c, Eigen::Vector3d(1.2, -0.1, -0.1), 0.1), std::invalid_argument);
  EXPECT_THROW(discreteCvar(Eigen::VectorXd(), Eigen::VectorXd(), 0.1), std::invalid_argument);
}

TEST(CertifiedBound, ZeroRadiusIsTheNominalCvar) {
  // With epsilon = 0 and Phi square and invertible, ||Phi^T (mu - beta)|| <= 0 forces mu = beta:
  // the dual set is the single point beta, so B = CVaR^beta(c).
  std::mt19937 rng(11);
  for (int m = 3; m <= 5; ++m) {
    for (double alpha : {0.05, 0.1, 0.3}) {
      const CertifiedBoundInput in = realistic(m, rng, 0.0, alpha);
      const CertifiedBoundResult r = certifiedBound(in);
      ASSERT_TRUE(r.bounded);
      EXPECT_TRUE(r.converged);
      EXPECT_NEAR(r.bound, discreteCvar(in.c, in.beta, alpha), 1e-9) << "m " << m;
      EXPECT_GE(r.bound, discreteCvar(in.c, in.beta, alpha) - 1e-12);  // always an upper bound
    }
  }
}

TEST(CertifiedBound, ZeroRadiusWithBetaOnTheSimplexBoundary) {
  // No strictly positive dual point exists here, so this is the degenerate case the barrier
  // cannot follow; the answers are still closed forms.
  CertifiedBoundInput in;
  in.phi = choleskyFeatures(threeSamples(), 0.5);
  in.c = Eigen::Vector3d(-3.2, -0.4, 0.3);
  in.alpha = 0.2;
  in.epsilon = 0.0;
  in.beta = Eigen::Vector3d(1.0, 0.0, 0.0);  // a point mass: CVaR of any level is c_1
  CertifiedBoundResult r = certifiedBound(in);
  ASSERT_TRUE(r.bounded && r.converged);
  EXPECT_NEAR(r.bound, -3.2, 1e-12);
  in.beta = Eigen::Vector3d(0.5, 0.5, 0.0);  // the 20% tail is all at c_2 = -0.4
  r = certifiedBound(in);
  ASSERT_TRUE(r.bounded && r.converged);
  EXPECT_NEAR(r.bound, -0.4, 1e-12);
  EXPECT_GE(worstSlack(in, r.t, r.g0, r.w), -1e-12);
  EXPECT_NEAR(objective(in, r.t, r.g0, r.w), r.bound, 1e-12);
  in.beta = Eigen::Vector3d(0.7, 0.5, -0.2);  // sums to 1, but no distribution: vacuous
  r = certifiedBound(in);
  EXPECT_FALSE(r.bounded);
}

TEST(CertifiedBound, LargeRadiusIsTheWorstSample) {
  // ||Phi^T (mu - beta)|| is convex in mu, so its maximum over the simplex is at a vertex: a
  // radius above max_j ||Phi^T (e_j - beta)|| puts the whole simplex in the ball, and the worst
  // distribution is a point mass on the worst sample: B = max_j c_j.
  std::mt19937 rng(5);
  for (int m : {3, 5, 9}) {
    CertifiedBoundInput in = realistic(m, rng, 0.0, 0.1);
    double reach = 0;
    for (int j = 0; j < m; ++j)
      reach =
          std::max(reach, (in.phi.transpose() * (Eigen::VectorXd::Unit(m, j) - in.beta)).norm());
    in.epsilon = 1.5 * reach;
    const CertifiedBoundResult r = certifiedBound(in);
    ASSERT_TRUE(r.bounded);
    EXPECT_TRUE(r.converged);
    EXPECT_NEAR(r.bound, in.c.maxCoeff(), 1e-9) << "m " << m;
  }
}

// Brute-force dual for m = 3 on the grid mu = (a, b, n - a - b) / n: the largest CVaR^mu over
// grid points with ||Phi^T (mu - beta)|| <= radius (-inf if there are none), for each radius.
std::vector<double> gridDual(const CertifiedBoundInput& in, int n,
                             const std::vector<double>& radii) {
  std::vector<double> best(radii.size(), -kInf);
  for (int a = 0; a <= n; ++a) {
    for (int b = 0; a + b <= n; ++b) {
      const Eigen::Vector3d mu(a / double(n), b / double(n), (n - a - b) / double(n));
      const double dist = (in.phi.transpose() * (mu - in.beta)).norm();
      if (dist > *std::max_element(radii.begin(), radii.end())) continue;
      const double value = discreteCvar(in.c, mu, in.alpha);
      for (size_t k = 0; k < radii.size(); ++k)
        if (dist <= radii[k]) best[k] = std::max(best[k], value);
    }
  }
  return best;
}

TEST(CertifiedBound, MatchesBruteForceDualOnAGrid) {
  // Tolerance. Every CVaR^mu is a minimum over t in [-max c, -min c] of functions linear in mu
  // with coefficients (c_j + t)_+ / alpha in [0, L], L = (max c - min c) / alpha, so it is
  // L-Lipschitz in the 1-norm. Rounding (mu_1, mu_2) down to the grid moves mu by less than 4h
  // in the 1-norm (h = 1/n) and Phi^T mu by less than 4h max_j ||Phi_j|| = 4h (unit rows). So:
  //  - every grid value with radius eps is a dual value: B >= grid(eps) (weak duality);
  //  - the dual optimum has a grid point within 4h, feasible for radius eps + 4h, whose value is
  //    at least B - 4 L h: grid(eps + 4h) >= B - 4 L h.
  const Eigen::MatrixXd pts = threeSamples();
  const int n = 3000;
  const double h = 1.0 / n;
  struct Case {
    Eigen::Vector3d beta;
    std::vector<double> radii;
  };
  // The worst sample's nominal weight (0.2) is below alpha, so the bound rises with the radius
  // from CVaR^beta towards max c = 0; the second beta reaches the simplex only beyond eps ~0.1.
  const std::vector<Case> cases = {
      {Eigen::Vector3d(0.5, 0.3, 0.2), {0.02, 0.05, 0.1}},
      {Eigen::Vector3d(0.6, 0.5, -0.1), {0.15, 0.2, 0.3, 0.4}},  // beta outside the simplex
  };
  for (const Case& k : cases) {
    CertifiedBoundInput in;
    in.phi = choleskyFeatures(pts, 0.5);
    in.c = losses(Eigen::Vector2d(-0.3, 1.2), pts, 0.5);  // (-1.03, -1.52, 0.00)
    in.alpha = 0.3;
    in.beta = k.beta;
    const double lipschitz = (in.c.maxCoeff() - in.c.minCoeff()) / in.alpha;
    std::vector<double> radii = k.radii;
    for (double eps : k.radii) radii.push_back(eps + 4 * h);
    const std::vector<double> grid = gridDual(in, n, radii);
    double previous = -kInf;
    for (size_t i = 0; i < k.radii.size(); ++i) {
      in.epsilon = k.radii[i];
      const CertifiedBoundResult r = certifiedBound(in);
      ASSERT_TRUE(r.bounded) << "eps " << in.epsilon;
      ASSERT_GT(grid[i], -kInf);
      EXPECT_GE(r.bound, grid[i] - 1e-9) << "eps " << in.epsilon;
      EXPECT_GE(grid[i + k.radii.size()], r.bound - 4 * lipschitz * h) << "eps " << in.epsilon;
      // The radii are far enough apart for the bounds to differ by more than the resolution,
      // so the two checks above pin each one, not just their common range.
      EXPECT_GT(r.bound, previous + 8 * lipschitz * h) << "eps " << in.epsilon;
      previous = r.bound;
    }
  }
}

TEST(CertifiedBound, EmptyBallIsVacuous) {
  CertifiedBoundInput in;
  in.phi = choleskyFeatures(threeSamples(), 0.5);
  in.c = Eigen::Vector3d(-3.2, -0.4, 0.3);
  in.beta = Eigen::Vector3d(0.2, 0.1, 0.1);  // sums to 0.4
  in.epsilon = 1e-3;
  in.alpha = 0.1;
  // The nearest point of the simplex to beta is beta + 0.2 (1, 1, 1), at Euclidean distance
  // 0.6 / sqrt(3), so ||Phi^T (mu - beta)|| >= sigma_min(Phi) 0.6 / sqrt(3) for every mu.
  const double sigma_min = Eigen::JacobiSVD<Eigen::MatrixXd>(in.phi).singularValues().minCoeff();
  ASSERT_GT(sigma_min * 0.6 / std::sqrt(3.0), 100 * in.epsilon);
  const CertifiedBoundResult r = certifiedBound(in);
  EXPECT_FALSE(r.bounded);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.bound, -kInf);
  EXPECT_EQ(r.mu.size(), 0);

  // beta summing to 1 but outside the simplex: vacuous for a radius that reaches no
  // distribution (by the brute-force grid, with margin for its resolution), bounded otherwise.
  in.beta = Eigen::Vector3d(0.6, 0.5, -0.1);
  const std::vector<double> grid = gridDual(in, 1000, {0.03, 0.3});
  ASSERT_EQ(grid[0], -kInf);
  ASSERT_GT(grid[1], -kInf);
  in.epsilon = 0.02;
  EXPECT_FALSE(certifiedBound(in).bounded);
  in.epsilon = 0.3;
  EXPECT_TRUE(certifiedBound(in).bounded);
}

TEST(CertifiedBound, InvalidInputsThrow) {
  CertifiedBoundInput good;
  good.phi = choleskyFeatures(threeSamples(), 0.5);
  good.c = Eigen::Vector3d(-1.0, 0.4, -0.1);
  good.beta = Eigen::Vector3d(0.4, 0.3, 0.3);
  EXPECT_NO_THROW(certifiedBound(good));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto throws = [&](auto edit) {
    CertifiedBoundInput in = good;
    edit(in);
    EXPECT_THROW(certifiedBound(in), std::invalid_argument);
  };
  throws([](CertifiedBoundInput& in) { in.beta = Eigen::Vector2d(0.5, 0.5); });
  throws([](CertifiedBoundInput& in) { in.phi = in.phi.topRows(2).eval(); });
  throws([](CertifiedBoundInput& in) { in.c = Eigen::VectorXd(); });
  throws([](CertifiedBoundInput& in) { in.alpha = 0.0; });
  throws([](CertifiedBoundInput& in) { in.alpha = 1.0; });
  throws([](CertifiedBoundInput& in) { in.alpha = -0.1; });
  throws([&](CertifiedBoundInput& in) { in.alpha = nan; });
  throws([](CertifiedBoundInput& in) { in.epsilon = -0.1; });
  throws([&](CertifiedBoundInput& in) { in.epsilon = nan; });
  throws([](CertifiedBoundInput& in) { in.epsilon = kInf; });
  throws([&](CertifiedBoundInput& in) { in.c(1) = nan; });
  throws([&](CertifiedBoundInput& in) { in.phi(2, 1) = kInf; });
  EXPECT_THROW(certifiedBound(good, 0.0), std::invalid_argument);
  EXPECT_THROW(certifiedBound(good, -1e-9), std::invalid_argument);
}

TEST(CertifiedBound, ReturnedPointIsFeasibleAndAttainsTheBound) {
  for (const CertifiedBoundInput& in : plannerInstances()) {
    const CertifiedBoundResult r = certifiedBound(in);
    ASSERT_TRUE(r.bounded);
    EXPECT_TRUE(r.converged);
    ASSERT_EQ(r.w.size(), in.phi.cols());
    EXPECT_GE(worstSlack(in, r.t, r.g0, r.w), -1e-8);
    EXPECT_NEAR(objective(in, r.t, r.g0, r.w), r.bound, 1e-8);
  }
}

TEST(CertifiedBound, ReturnedDistributionCertifiesTheBound) {
  // Weak duality: for mu in the simplex and the ball, CVaR^mu(c) <= B <= bound. The solver's mu
  // evaluated by discreteCvar therefore pins B within bound - CVaR^mu(c), which must be within
  // the requested tolerance.
  for (const CertifiedBoundInput& in : plannerInstances()) {
    for (double tol : {1e-10, 1e-6}) {
      const CertifiedBoundResult r = certifiedBound(in, tol);
      ASSERT_TRUE(r.bounded && r.converged);
      ASSERT_EQ(r.mu.size(), in.c.size());
      EXPECT_GE(r.mu.minCoeff(), 0.0);
      EXPECT_NEAR(r.mu.sum(), 1.0, 1e-12);
      EXPECT_LE((in.phi.transpose() * (r.mu - in.beta)).norm(), in.epsilon + 1e-9);
      const double dual = discreteCvar(in.c, r.mu, in.alpha);
      EXPECT_GE(r.bound, dual - 1e-9);
      EXPECT_LE(r.bound - dual, tol + 1e-9);
      EXPECT_LE(r.gap, tol);
    }
  }
}

TEST(CertifiedBound, SensitivityMatchesFiniteDifferences) {
  for (const CertifiedBoundInput& in : plannerInstances()) {
    const CertifiedBoundResult r = certifiedBound(in);
    ASSERT_EQ(r.dbound_dc.size(), in.c.size());
    EXPECT_NEAR(r.dbound_dc.sum(), 1.0, 1e-8);
    EXPECT_GE(r.dbound_dc.minCoeff(), -1e-8);
    // Central differences with step 1e-5: the bound is accurate to 1e-10, so the quotient to
    // ~1e-5, and B is piecewise smooth in c (convex, a max over mu of convex functions).
    const double step = 1e-5;
    for (int j = 0; j < in.c.size(); j += std::max<int>(1, in.c.size() / 9)) {
      CertifiedBoundInput up = in, down = in;
      up.c(j) += step;
      down.c(j) -= step;
      const double fd = (certifiedBound(up).bound - certifiedBound(down).bound) / (2 * step);
      EXPECT_NEAR(r.dbound_dc(j), fd, 1e-4) << "sample " << j;
    }
  }
}

TEST(CertifiedBound, BoundGrowsWithTheRadiusBetweenItsEnds) {
  // The ball only grows with epsilon, so B is non-decreasing, from CVaR^beta at 0 to max_j c_j.
  std::mt19937 rng(8);
  const CertifiedBoundInput base = realistic(9, rng, 0.0, 0.1);
  const double low = discreteCvar(base.c, base.beta, base.alpha), high = base.c.maxCoeff();
  double previous = low - 1e-9;
  for (double eps : {1e-6, 1e-3, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0}) {
    CertifiedBoundInput in = base;
    in.epsilon = eps;
    const CertifiedBoundResult r = certifiedBound(in);
    ASSERT_TRUE(r.bounded);
    EXPECT_GE(r.bound, previous - 1e-9) << "eps " << eps;
    EXPECT_LE(r.bound, high + 1e-9) << "eps " << eps;
    previous = r.bound;
  }
}

TEST(CertifiedBound, EqualLossesGiveThatLoss) {
  // Every distribution on equal losses has CVaR equal to that loss.
  std::mt19937 rng(4);
  CertifiedBoundInput in = realistic(9, rng, 0.2, 0.1);
  in.c.setConstant(-2.5);
  const CertifiedBoundResult r = certifiedBound(in);
  ASSERT_TRUE(r.bounded);
  EXPECT_NEAR(r.bound, -2.5, 1e-9);
}

TEST(CertifiedBound, ReusableSolverAgreesWithTheFreeFunction) {
  CertifiedBoundSolver solver;
  CertifiedBoundResult r;
  for (int pass = 0; pass < 2; ++pass) {
    for (const CertifiedBoundInput& in : plannerInstances()) {
      solver.solve(in, 1e-10, r);
      const CertifiedBoundResult once = certifiedBound(in);
      EXPECT_EQ(r.bound, once.bound);
      EXPECT_EQ(r.iterations, once.iterations);
      EXPECT_EQ(r.w, once.w);
    }
  }
}

}  // namespace
}  // namespace drcmpc
