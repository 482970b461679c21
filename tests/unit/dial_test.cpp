// The robustness dial (docs/robustness.md, "The dial"): the ball around a distribution is nested in
// epsilon, its worst case runs from the centre's own CVaR at epsilon 0 to the largest support loss
// at the saturation radius, and the planner reports that range.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "core/planner/planner.h"
#include "core/predict/rbf_kernel.h"
#include "core/risk/ball_centre.h"
#include "core/risk/certified_bound.h"
#include "core/risk/saturation_radius.h"
#include "core/risk/simplex_distance.h"
#include "test_fixtures.h"

namespace drcmpc::test {
namespace {

// CVaR_alpha of a discrete distribution by its definition as the mean of the worst alpha-tail,
// written here without the planner's code: sort by loss, take mass from the top until alpha.
double tailMeanCvar(const Eigen::VectorXd& c, const Eigen::VectorXd& w, double alpha) {
  std::vector<int> order(static_cast<size_t>(c.size()));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return c[a] > c[b]; });
  double mass = 0.0, sum = 0.0;
  for (int j : order) {
    if (mass >= alpha) break;
    const double take = std::min(w[j], alpha - mass);
    sum += take * c[j];
    mass += take;
  }
  return sum / alpha;
}

struct RandomCase {
  Eigen::MatrixXd phi;     // full-rank features (Cholesky factor of the Gram matrix)
  Eigen::VectorXd beta;    // signed CKME-like weights summing to one (zero on extra points)
  Eigen::VectorXd losses;  // d_safe - |p - y_j|^2 at a random plan position
};

// m samples around the origin and `extra` support points with no nominal weight between them
// and the plan position p (as the reachable cells are): somewhere for the worst case to go.
RandomCase randomCase(std::mt19937& rng, int m, double length, int extra = 0) {
  std::normal_distribution<double> n01(0.0, 1.0);
  const Eigen::Vector2d p(1.0 + 0.3 * n01(rng), 0.3 * n01(rng));
  Eigen::MatrixXd y(m + extra, 2);
  for (int j = 0; j < m; ++j) y.row(j) << 0.2 * n01(rng), 0.2 * n01(rng);
  for (int k = 0; k < extra; ++k) {
    const double f = (k + 1.0) / (extra + 1.0);
    y.row(m + k) = f * p.transpose() + 0.05 * Eigen::RowVector2d(n01(rng), n01(rng));
  }
  RandomCase rc;
  // A small jitter keeps the factor defined; its features are then exact for the jittered kernel.
  const int n = m + extra;
  rc.phi = Eigen::LLT<Eigen::MatrixXd>(RbfKernel(length).gram(y) +
                                       1e-9 * Eigen::MatrixXd::Identity(n, n))
               .matrixL();
  rc.beta = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < m; ++j) rc.beta[j] = 1.0 / m + 0.15 * n01(rng);
  rc.beta.head(m).array() += (1.0 - rc.beta.sum()) / m;
  rc.losses.resize(n);
  for (int j = 0; j < n; ++j) rc.losses[j] = 0.5 - (p - y.row(j).transpose()).squaredNorm();
  return rc;
}

double exactBound(const RandomCase& rc, const Eigen::VectorXd& centre, double eps, double alpha) {
  CertifiedBoundInput in;
  in.c = rc.losses;
  in.beta = centre;
  in.phi = rc.phi;
  in.epsilon = eps;
  in.alpha = alpha;
  // As the planner reports it: the certificate's bound, and max_j c_j, also an upper bound of B,
  // for the inner solve's stall at a radius ~0 (core/planner/dr_safety_set.h).
  return std::min(certifiedBound(in, 1e-11).bound, rc.losses.maxCoeff());
}

TEST(Dial, TheDistributionCentreIsTheSimplexProjection) {
  // (0.8, 0.6, -0.4) sums to one; tau = (0.8 + 0.6 - 1) / 2 = 0.2: (0.6, 0.4, 0).
  const Eigen::VectorXd c = distributionCentre(Eigen::Vector3d(0.8, 0.6, -0.4));
  EXPECT_NEAR(c[0], 0.6, 1e-15);
  EXPECT_NEAR(c[1], 0.4, 1e-15);
  EXPECT_EQ(c[2], 0.0);
}

TEST(Dial, TheBoundRunsFromTheNominalCvarToTheLargestLossNestedInEpsilon) {
  std::mt19937 rng(24);
  const double alpha = 0.1;
  int saturated_cases = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const int m = 4 + trial % 6;
    const RandomCase rc = randomCase(rng, m, trial % 2 ? 0.3 : 1.0, 1 + trial % 5);
    const Eigen::VectorXd centre = distributionCentre(rc.beta);
    ASSERT_NEAR(centre.sum(), 1.0, 1e-12);
    ASSERT_GE(centre.minCoeff(), 0.0);
    // epsilon 0: the ball around a distribution under a full-rank kernel is that distribution.
    const double nominal = tailMeanCvar(rc.losses, centre, alpha);
    EXPECT_NEAR(exactBound(rc, centre, 0.0, alpha), nominal, 1e-6) << "trial " << trial;
    const double eps_sat = saturationRadius(rc.phi, centre, rc.losses, alpha).radius;
    const double top = rc.losses.maxCoeff();
    double last = -1e300;
    for (double f : {0.0, 0.1, 0.25, 0.5, 0.75, 0.9, 1.0, 1.2, 2.0}) {
      const double b = exactBound(rc, centre, f * eps_sat, alpha);
      EXPECT_GE(b, last - 1e-8) << "trial " << trial << " eps " << f * eps_sat;
      EXPECT_LE(b, top + 1e-8);
      last = b;
    }
    // At and past the saturation radius the worst case is the largest loss; just below it, not
    // (unless the centre already saturates).
    EXPECT_NEAR(exactBound(rc, centre, 1.0001 * eps_sat, alpha), top, 1e-6) << "trial " << trial;
    if (eps_sat > 1e-6) {
      EXPECT_LT(exactBound(rc, centre, 0.95 * eps_sat, alpha), top - 1e-9) << "trial " << trial;
      ++saturated_cases;
    }
  }
  EXPECT_GT(saturated_cases, 20);  // the cases exercise a range, not centres already saturated
}

TEST(Dial, SaturationRadiusAndDistanceMatchABruteForceOverTheSimplex) {
  // m = 3: every distribution on a fine grid of the simplex.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 6; ++trial) {
    const RandomCase rc = randomCase(rng, 3, 0.5);
    const double alpha = 0.3;
    const Eigen::VectorXd centre = distributionCentre(rc.beta);
    int top = 0;
    rc.losses.maxCoeff(&top);
    double best_sat = 1e300, best_dist = 1e300;
    const int n = 1500;
    for (int a = 0; a <= n; ++a)
      for (int b = 0; a + b <= n; ++b) {
        const Eigen::Vector3d w(a / double(n), b / double(n), (n - a - b) / double(n));
        const double to_embedding = (rc.phi.transpose() * (w - rc.beta)).norm();
        best_dist = std::min(best_dist, to_embedding);
        if (w[top] >= alpha)
          best_sat = std::min(best_sat, (rc.phi.transpose() * (w - centre)).norm());
      }
    const double sat = saturationRadius(rc.phi, centre, rc.losses, alpha).radius;
    EXPECT_LE(sat, best_sat + 1e-9) << "trial " << trial;   // FISTA's point is at least as good
    EXPECT_NEAR(sat, best_sat, 2e-3) << "trial " << trial;  // the grid's resolution
    const double dist = mmdDistanceToSimplex(rc.phi, rc.beta).distance;
    EXPECT_NEAR(dist, best_dist, 2e-3) << "trial " << trial;
  }
}

TEST(Dial, TheBallsKernelLengthDoesNotChangeTheCkmePrediction) {
  // The ambiguity geometry is the output kernel's; the CKME's weights come from the input kernel.
  const auto base = fixtureCkme();
  CkmeModel wide = base->model();
  for (CkmeStepData& st : wide.steps) st.output_length_scale = 0.5;
  const auto other = std::make_shared<const FittedCkme>(wide);
  CkmePredictor a(base), b(other);
  const State ego(0, 0.5, 0, 10), obstacle(8, 0.6, 0.02, 1.2);
  a.prepare(ego, obstacle);
  b.prepare(ego, obstacle);
  Eigen::VectorXd plan(16);
  for (int k = 0; k < 8; ++k) plan.segment<2>(2 * k) << 1.0 * (k + 1), 0.5 + 0.05 * k;
  for (int i = 1; i <= 8; ++i)
    EXPECT_EQ(a.mean(i, plan.head(2 * (i - 1)), nullptr),
              b.mean(i, plan.head(2 * (i - 1)), nullptr));
  EXPECT_NE(base->dr(3).phi, other->dr(3).phi);  // while the ball's geometry does change
}

// The planner at Scenario I's snapshot on the reachable support: the planned distance to the
// obstacle's prediction does not shrink as epsilon grows, and the response reports the range.
TEST(Dial, ThePlannedDistanceIsNonDecreasingInEpsilonAndTheRangeIsReported) {
  PlannerConfig c = testConfig();
  c.dr_support = DrSupport::Reachable;
  PlannerSuite suite(c, fixtureCkme());
  PlanRequest req = scenarioOneRequest("drcmpc");
  req.report_support = true;
  double last = -1.0;
  for (double eps : {0.0, 0.02, 0.05, 0.1, 0.15, 0.3, 0.6}) {
    req.epsilon = eps;
    suite.resetWarmStart();
    const PlanResponse r = suite.plan(req);
    ASSERT_EQ(r.status, PlanStatus::Solved) << "eps " << eps << ": " << r.message;
    ASSERT_EQ(r.dr_centre, "distribution");
    ASSERT_EQ(r.saturation_radius.size(), 1u);
    ASSERT_EQ(r.distance_to_distributions.size(), 1u);
    ASSERT_EQ(r.obstacles[0].support.size(), static_cast<size_t>(c.horizon));
    double closest = 1e300;
    for (int i = 1; i <= c.horizon; ++i) {
      closest = std::min(closest, (r.states[static_cast<size_t>(i)].head<2>() -
                                   r.obstacles[0].predicted[static_cast<size_t>(i - 1)])
                                      .norm());
      const StepSupport& s = r.obstacles[0].support[static_cast<size_t>(i - 1)];
      EXPECT_TRUE(s.has_box);
      EXPECT_FALSE(s.cells.empty());
      EXPECT_EQ(s.weights.size(), s.samples.size() + s.cells.size());
      double total = 0.0;
      for (double w : s.weights) {
        EXPECT_GE(w, 0.0);
        total += w;
      }
      EXPECT_NEAR(total, 1.0, 1e-12);  // the centre is a distribution
      EXPECT_GE(r.saturation_radius[0][static_cast<size_t>(i - 1)], 0.0);
      EXPECT_GE(r.distance_to_distributions[0][static_cast<size_t>(i - 1)], 0.0);
      // Nothing is added to the radius asked beyond the inner problem's minimum.
      EXPECT_LE(r.epsilon_effective[0][static_cast<size_t>(i - 1)], std::max(eps, 0.005) + 1e-12);
    }
    EXPECT_GE(closest, last - 1e-4) << "eps " << eps;
    last = closest;
  }
}

}  // namespace
}  // namespace drcmpc::test
