// Closed-loop episodes of NMPC, CMPC and DRCMPC among 0-4 obstacles (and DRCMPC on the samples'
// support among 1-2), every `solved` step checked by the independent oracle (tests/oracle,
// docs/testing.md): its own re-simulation of the controls, its own CKME predictions (CMPC's
// safety is measured against them, not against the planner's reported ones), and its own
// worst-case CVaR over the MMD ball for DRCMPC. Short episodes of the default horizon: many cheap
// solves rather than long runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <string>
#include <tuple>

#include "core/sim/simulator.h"
#include "oracle_gtest.h"
#include "test_fixtures.h"

namespace drcmpc::test {
namespace {

constexpr int kSteps = 35;

std::shared_ptr<const FittedCkme> sharedCkme() {
  static const auto m = fixtureCkme();
  return m;
}

// Scenario I's ego with the first n of four obstacles along both lanes.
Scenario obstacles(int n) {
  Scenario s;
  s.name = "oracle-" + std::to_string(n);
  s.steps = kSteps;
  const State starts[] = {State(10.0, 0.5, 0.0, 1.0), State(20.0, 1.5, 0.0, 1.0),
                          State(32.0, 0.5, 0.0, 2.0), State(45.0, 1.5, 0.0, 2.0)};
  for (int o = 0; o < n; ++o) {
    ObstacleSpec spec;
    spec.id = "obstacle-" + std::to_string(o + 1);
    spec.initial = starts[o];
    spec.goal = Eigen::Vector2d(400.0, starts[o][1]);
    s.obstacles.push_back(spec);
  }
  return s;
}

using Case = std::tuple<std::string, int>;

class ClosedLoopOracle : public ::testing::TestWithParam<Case> {};

TEST_P(ClosedLoopOracle, EverySolvedStepPassesTheOracle) {
  const auto& [name, n] = GetParam();
  // "drcmpc_samples": DRCMPC on the paper's support, the samples alone.
  const bool samples = name == "drcmpc_samples";
  const std::string planner = samples ? "drcmpc" : name;
  PlannerConfig base = testConfig();
  if (samples) base.dr_support = DrSupport::Samples;
  const PlannerConfig config = offlineConfig(base);
  // The ego's plans come from a suite of the same configuration that also reports the support,
  // so that the oracle can check the reachable cells the certificate used.
  PlannerSuite suite(config, sharedCkme());
  EgoPolicy ego;
  setEgoDriver(ego, planner);
  ego.plan_source = [&suite](const PlanRequest& r) {
    PlanRequest with_support = r;
    with_support.report_support = true;
    return suite.plan(with_support);
  };
  Simulator sim(config, sharedCkme());
  const CkmeModel* model = planner == "nmpc" ? nullptr : &sharedCkme()->model();
  int solved = 0, softened = 0, steps = 0;
  // DRCMPC: the oracle's largest worst case, how far the reported bound lies above it (the
  // features' truncated ball is larger than the kernel's) and above the worst case over the
  // features' ball, and the oracle's own primal-dual gap.
  double largest_primal = -1e300, largest_excess = 0.0, largest_gap = 0.0,
         largest_features_excess = 0.0;
  for (ObstacleBehavior behavior :
       {ObstacleBehavior::ConstantVelocity, ObstacleBehavior::Neutral}) {
    suite.resetWarmStart();
    SimulationOptions opt;
    opt.behavior = behavior;
    const Episode e = sim.run(obstacles(n), ego, opt);
    for (const StepRecord& step : e.steps) {
      ++steps;
      ASSERT_NE(step.response.status, PlanStatus::Invalid) << step.response.message;
      // solved_soft steps too: the oracle holds them to the hard promise less their slack.
      if (!oracle::oracleChecks(step.response.status)) continue;
      if (step.response.status == PlanStatus::Solved)
        ++solved;
      else
        ++softened;
      const oracle::OracleVerdict v = oracle::expectOracleAccepts(
          model, step.request, config, step.response,
          std::string(", ") + toString(behavior) + " step " + std::to_string(step.k));
      for (const oracle::DrStepCheck& d : v.dr) {
        largest_primal = std::max(largest_primal, d.primal);
        largest_excess = std::max(largest_excess, d.reported - d.primal);
        largest_gap = std::max(largest_gap, d.dual - d.primal);
        largest_features_excess = std::max(largest_features_excess, d.reported - d.primal_features);
      }
    }
  }
  std::cout << name << " with " << n << " obstacles: " << solved << " of " << steps
            << " steps solved, " << softened << " solved_soft, all of them checked";
  if (planner == "drcmpc" && n > 0)
    std::cout << "; worst case at most " << largest_primal << " m^2, reported bound at most "
              << largest_excess << " above it and " << largest_features_excess
              << " above the features' ball's, oracle's gap at most " << largest_gap;
  std::cout << "\n";
  // Most steps of these episodes are solvable: a planner that stopped solving would leave the
  // oracle nothing to check.
  EXPECT_GE(solved, steps * 3 / 4);
}

std::string caseName(const ::testing::TestParamInfo<Case>& info) {
  return std::get<0>(info.param) + "_" + std::to_string(std::get<1>(info.param)) + "_obstacles";
}

INSTANTIATE_TEST_SUITE_P(Planners, ClosedLoopOracle,
                         ::testing::Combine(::testing::Values("nmpc", "cmpc", "drcmpc"),
                                            ::testing::Values(0, 1, 2, 3, 4)),
                         caseName);
INSTANTIATE_TEST_SUITE_P(SamplesSupport, ClosedLoopOracle,
                         ::testing::Combine(::testing::Values("drcmpc_samples"),
                                            ::testing::Values(1, 2)),
                         caseName);

}  // namespace
}  // namespace drcmpc::test
