// The MMD estimator of tab:divergence (study/mmd.h) against hand-computed values, and the
// table's sets (study/mmd_table.h).
#include <gtest/gtest.h>

#include <cmath>

#include "study/mmd.h"
#include "study/mmd_table.h"

namespace drcmpc {
namespace {

Eigen::MatrixXd rows(std::initializer_list<std::initializer_list<double>> r) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(r.size()),
                    static_cast<Eigen::Index>(r.begin()->size()));
  Eigen::Index i = 0;
  for (const auto& row : r) {
    Eigen::Index j = 0;
    for (double v : row) m(i, j++) = v;
    ++i;
  }
  return m;
}

TEST(Mmd, OfASetWithItselfIsZero) {
  const Eigen::MatrixXd X = rows({{0.0, 1.0}, {2.0, -1.0}, {0.5, 0.5}, {3.0, 3.0}});
  const MmdEstimate e = empiricalMmd(X, X, 0.7);
  EXPECT_NEAR(e.mmd2_biased, 0.0, 1e-15);
  EXPECT_NEAR(e.mmd_biased, 0.0, 1e-7);
  ASSERT_TRUE(e.mmd2_unbiased.has_value());
  // Unbiased of X against itself: the off-diagonal means cancel except for the diagonal of
  // K_XY, which the cross term keeps: 2 * (mean_offdiag - mean_all) = 2 * (S/12 - (S+4)/16)
  // with S the off-diagonal sum; it is negative, not zero (the U-statistic is not a distance).
  EXPECT_LT(*e.mmd2_unbiased, 0.0);
}

TEST(Mmd, MatchesAHandComputedExample) {
  // X = {0}, Y = {1}, l = 1: k(0, 1) = exp(-1/2).
  //   MMD_b^2 = 1 + 1 - 2 exp(-1/2) = 0.786938680574733
  const MmdEstimate one = empiricalMmd(rows({{0.0}}), rows({{1.0}}), 1.0);
  EXPECT_NEAR(one.mmd2_biased, 2.0 - 2.0 * std::exp(-0.5), 1e-15);
  EXPECT_NEAR(one.mmd2_biased, 0.786938680574733, 1e-12);
  EXPECT_NEAR(one.mmd_biased, std::sqrt(0.786938680574733), 1e-12);
  EXPECT_FALSE(one.mmd2_unbiased.has_value()) << "n = m = 1 has no U-statistic";

  // X = {0, 1}, Y = {2, 4}, l = 1, a = exp(-1/2), b = exp(-2), c = exp(-9/2), d = exp(-8):
  //   K_XX = [1 a; a 1], K_YY = [1 b; b 1] (|2 - 4|^2 / 2 = 2),
  //   K_XY = [k(0,2) k(0,4); k(1,2) k(1,4)] = [b d; a c]
  //   biased:   (2 + 2a)/4 + (2 + 2b)/4 - 2 (a + b + c + d)/4 = 0.80327 + 0.56767 - 0.37666
  //   unbiased: 2a/2 + 2b/2 - 2 (a + b + c + d)/4            = 0.74187 - 0.37666
  const double a = std::exp(-0.5), b = std::exp(-2.0), c = std::exp(-4.5), d = std::exp(-8.0);
  const MmdEstimate two = empiricalMmd(rows({{0.0}, {1.0}}), rows({{2.0}, {4.0}}), 1.0);
  ASSERT_TRUE(two.mmd2_unbiased.has_value());
  const double biased = (2 + 2 * a) / 4 + (2 + 2 * b) / 4 - 2 * (b + d + a + c) / 4;
  const double unbiased = a + b - 2 * (b + d + a + c) / 4;
  EXPECT_NEAR(two.mmd2_biased, biased, 1e-14);
  EXPECT_NEAR(two.mmd2_biased, 0.9942777704, 1e-9);  // the arithmetic above, evaluated
  EXPECT_NEAR(*two.mmd2_unbiased, 0.3652107419, 1e-9);
  EXPECT_NEAR(*two.mmd2_unbiased, unbiased, 1e-14);
  EXPECT_EQ(two.n, 2);
  EXPECT_EQ(two.m, 2);
}

TEST(Mmd, BandwidthChangesTheValueAndBadInputIsRefused) {
  const Eigen::MatrixXd X = rows({{0.0}}), Y = rows({{1.0}});
  EXPECT_NEAR(empiricalMmd(X, Y, 2.0).mmd2_biased, 2.0 - 2.0 * std::exp(-1.0 / 8.0), 1e-15);
  EXPECT_THROW(empiricalMmd(X, rows({{1.0, 2.0}}), 1.0), std::invalid_argument);
  EXPECT_THROW(empiricalMmd(Eigen::MatrixXd(0, 1), Y, 1.0), std::invalid_argument);
  EXPECT_THROW(empiricalMmd(X, Y, 0.0), std::invalid_argument);
}

// A Monte Carlo row whose single obstacle moves along x at speed v from x0 in lane y.
RunRow movingRow(const std::string& behavior, int run, double x0, double v, double y) {
  RunRow r;
  r.key = "s." + behavior + "." + std::to_string(run);
  r.scenario = "s";
  r.scenario_label = "S";
  r.setting = PlannerSetting::baseline(PlannerKind::Nmpc);
  r.behavior = behavior;
  r.run = run;
  r.obstacle_ids = {"obstacle-1"};
  std::vector<Eigen::Vector2d> path;
  for (int k = 0; k <= 10; ++k) path.emplace_back(x0 + 0.1 * k * v, y);
  r.obstacle_paths.push_back(path);
  return r;
}

TEST(MmdTable, FeaturesDropTheStartAndTheSetsSplitByRunParity) {
  const RunRow a = movingRow("neutral", 0, 10.0, 1.0, 0.5);
  const RunRow b = movingRow("neutral", 1, 12.5, 1.0, 0.5);
  EXPECT_EQ(trajectoryFeature(a), trajectoryFeature(b)) << "the start's x is not a feature";
  EXPECT_EQ(trajectoryFeature(a).size(), 22);
  EXPECT_DOUBLE_EQ(trajectoryFeature(a)[2 * 10], 1.0);  // px(10) - px(0) = 10 * 0.1 * 1
  EXPECT_DOUBLE_EQ(trajectoryFeature(a)[2 * 10 + 1], 0.5);

  StudyConfig c;
  StudyScenario s;
  s.label = "S";
  s.scenario.name = "s";
  c.scenarios = {s};
  c.behaviors = {ObstacleBehavior::Neutral, ObstacleBehavior::Adversarial};
  std::vector<RunRow> rows;
  for (int r = 0; r < 4; ++r) {
    rows.push_back(movingRow("neutral", r, 10.0 + r, 1.0, 0.5));
    rows.push_back(movingRow("adversarial", r, 10.0 + r, 3.0, 1.5));
  }
  RunRow nominal = movingRow("neutral", kNominalRun, 10.0, 9.0, 1.0);  // not a Monte Carlo run
  rows.push_back(nominal);
  const std::vector<MmdRow> t = mmdTable(c, rows);
  ASSERT_EQ(t.size(), 3u);  // neutral-neutral, adversarial-adversarial, neutral-adversarial
  EXPECT_EQ(t[0].behavior_a, "neutral");
  EXPECT_EQ(t[0].behavior_b, "neutral");
  EXPECT_EQ(t[0].estimate.n, 2);  // runs 0 and 2
  EXPECT_EQ(t[0].estimate.m, 2);  // runs 1 and 3
  // Identical trajectories within a behaviour: zero; across behaviours: not.
  EXPECT_NEAR(t[0].estimate.mmd2_biased, 0.0, 1e-15);
  EXPECT_NEAR(t[1].estimate.mmd2_biased, 0.0, 1e-15);
  EXPECT_GT(t[2].estimate.mmd_biased, 0.5);
  EXPECT_EQ(t[2].estimate.length_scale, t[0].estimate.length_scale) << "one kernel per scenario";
}

}  // namespace
}  // namespace drcmpc
