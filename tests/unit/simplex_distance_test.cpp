// Distance from a signed embedding to the nearest distribution, and the planner's use of it.
#include "core/risk/simplex_distance.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/planner/planner.h"
#include "core/predict/rbf_kernel.h"
#include "oracle_gtest.h"
#include "test_fixtures.h"

namespace drcmpc {
namespace {

Eigen::MatrixXd threePointFeatures() {
  Eigen::MatrixXd p(3, 2);
  p << 0.0, 0.0, 0.6, 0.1, 0.2, 0.7;
  return Eigen::LLT<Eigen::MatrixXd>(RbfKernel(0.5).gram(p)).matrixL();
}

TEST(SimplexDistance, ProjectionHandExample) {
  // (0.8, 0.6, -1): threshold tau = (0.8 + 0.6 - 1) / 2 = 0.2, so (0.6, 0.4, 0).
  const Eigen::Vector3d p = projectOntoSimplex(Eigen::Vector3d(0.8, 0.6, -1.0));
  EXPECT_NEAR(p[0], 0.6, 1e-12);
  EXPECT_NEAR(p[1], 0.4, 1e-12);
  EXPECT_NEAR(p[2], 0.0, 1e-12);
}

TEST(SimplexDistance, ZeroForADistribution) {
  const auto r = mmdDistanceToSimplex(threePointFeatures(), Eigen::Vector3d(0.2, 0.5, 0.3));
  EXPECT_LT(r.distance, 1e-9);
}

TEST(SimplexDistance, MatchesBruteForce) {
  const Eigen::MatrixXd phi = threePointFeatures();
  for (const Eigen::Vector3d& beta :
       {Eigen::Vector3d(1.5, -0.3, -0.2), Eigen::Vector3d(0.2, 0.1, 0.1),
        Eigen::Vector3d(-0.4, 0.9, 0.8)}) {
    double best = 1e300;
    const int n = 2000;
    for (int a = 0; a <= n; ++a)
      for (int b = 0; a + b <= n; ++b) {
        const Eigen::Vector3d mu(a / double(n), b / double(n), (n - a - b) / double(n));
        best = std::min(best, (phi.transpose() * (mu - beta)).norm());
      }
    const auto r = mmdDistanceToSimplex(phi, beta);
    EXPECT_NEAR(r.mu.sum(), 1.0, 1e-12);
    EXPECT_GE(r.mu.minCoeff(), 0.0);
    // The returned distance belongs to a feasible mu, so it can only exceed the true minimum;
    // the grid (step 5e-4) is within ~1e-3 of it.
    EXPECT_LE(r.distance, best + 1e-9);
    EXPECT_GT(r.distance, best - 2e-3);
  }
}

TEST(SimplexDistance, DrcmpcCertificateIsNeverVacuousByDefault) {
  const auto ckme = test::fixtureCkme();
  PlannerSuite suite(test::testConfig(), ckme);
  PlanRequest req = test::scenarioOneRequest("drcmpc");
  req.report_support = true;
  const PlanResponse r = suite.plan(req);
  ASSERT_EQ(r.status, PlanStatus::Solved) << r.message;
  oracle::expectOracleAccepts(&ckme->model(), req, test::testConfig(), r);
  ASSERT_EQ(r.risk.size(), 1u);
  ASSERT_EQ(r.epsilon_effective.size(), 1u);
  for (int i = 0; i < 8; ++i) {
    EXPECT_TRUE(std::isfinite(r.risk[0][i])) << "step " << i + 1;
    EXPECT_LE(r.risk[0][i], 1e-6) << "step " << i + 1;
    EXPECT_GE(r.epsilon_effective[0][i], r.epsilon[i]);
  }
}

TEST(SimplexDistance, PaperRadiusIsKeptWhenAsked) {
  PlannerConfig c = test::testConfig();
  c.dr_centre = DrCentre::Embedding;  // the paper's centre, whose radius is widened by default
  c.dr_support = DrSupport::Samples;
  c.dr_radius_reaches_distributions = false;
  const auto ckme = test::fixtureCkme();
  PlannerSuite suite(c, ckme);
  const PlanRequest req = test::scenarioOneRequest("drcmpc");
  const PlanResponse r = suite.plan(req);
  ASSERT_EQ(r.status, PlanStatus::Solved) << r.message;
  for (int i = 0; i < 8; ++i) EXPECT_EQ(r.epsilon_effective[0][i], r.epsilon[i]);
  // The paper's radius around the signed embedding: the oracle's ball is the same.
  oracle::expectOracleAccepts(&ckme->model(), req, c, r);
}

}  // namespace
}  // namespace drcmpc
