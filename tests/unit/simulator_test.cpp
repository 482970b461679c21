// The closed-loop simulator: obstacle behaviours as docs/problem.md section 6 has them, read from
// the episode log a run writes; determinism; and the Scenario I outcome the paper reports.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/sim/simulator.h"
#include "io/episode_log.h"
#include "io/plan_json.h"
#include "io/scenario_json.h"
#include "test_fixtures.h"

namespace drcmpc {
namespace {

Scenario scenarioFile(const std::string& name) {
  return loadScenarioFile(std::string(DRCMPC_SOURCE_DIR) + "/config/scenarios/" + name);
}

// The trajectories as a reader of the log sees them (header, steps, summary).
EpisodeTrajectories fromLog(const Episode& e) {
  const JsonLines lines = parseJsonLines(episodeLogText(e), "episode");
  EXPECT_EQ(lines.torn_lines, 0);
  auto t = trajectoriesFromRecords(lines.records);
  EXPECT_EQ(t.size(), 1u);
  return t.front();
}

TEST(Simulator, AdversarialObstacleFollowsTheVelocityLawStepByStep) {
  Simulator sim(test::testConfig(), nullptr);
  SimulationOptions opt;
  opt.behavior = ObstacleBehavior::Adversarial;
  opt.steps = 40;
  const Scenario s = scenarioFile("scenario1.json");
  const EpisodeTrajectories t = fromLog(sim.run(s, EgoPolicy{}, opt));
  ASSERT_EQ(t.agent_ids.size(), 2u);
  const auto& ego = t.states[0];
  const auto& obs = t.states[1];
  ASSERT_EQ(obs.size(), 41u);
  int speed_changes = 0;
  for (size_t k = 0; k + 1 < obs.size(); ++k) {
    const double expected =
        std::clamp(obs[k][kV] + 2.0 * (ego[k + 1][kV] - ego[k][kV]), 0.0, s.obstacles[0].v_max);
    EXPECT_NEAR(obs[k + 1][kV], expected, 1e-12) << "step " << k;
    EXPECT_NEAR(obs[k + 1][kPx], obs[k][kPx] + 0.1 * obs[k][kV], 1e-12) << "step " << k;
    EXPECT_EQ(obs[k + 1][kPy], s.obstacles[0].initial[kPy]) << "lane kept";
    EXPECT_EQ(obs[k + 1][kTheta], s.obstacles[0].initial[kTheta]) << "heading kept";
    if (std::abs(obs[k + 1][kV] - obs[k][kV]) > 1e-9) ++speed_changes;
  }
  EXPECT_GT(speed_changes, 3) << "the ego's speed changes must drive the obstacle's";
}

TEST(Simulator, CooperativeObstacleKeepsItsConstraintAgainstAConstantVelocityEgo) {
  Simulator sim(test::testConfig(), nullptr);
  Scenario s = scenarioFile("scenario1.json");
  EgoPolicy ego;
  ego.constant_velocity = true;
  SimulationOptions opt;
  opt.behavior = ObstacleBehavior::Cooperative;
  opt.steps = 50;
  const Episode e = sim.run(s, ego, opt);
  const EpisodeTrajectories t = fromLog(e);
  double min_sq = 1e9;
  for (size_t k = 0; k < t.states[0].size(); ++k) {
    EXPECT_EQ(t.states[0][k][kV], 10.0) << "ego speed at step " << k;
    min_sq = std::min(min_sq, (t.states[0][k].head<2>() - t.states[1][k].head<2>()).squaredNorm());
  }
  // The obstacle's NMPC predicts this ego exactly, so its constraint holds at every step.
  EXPECT_GE(min_sq, s.d_safe - 1e-5) << min_sq - s.d_safe;
  EXPECT_FALSE(e.summary.violation);
  // And it had to act: the ego closes 9 m/s on an obstacle 10 m ahead.
  EXPECT_GT(std::abs(t.states[1].back()[kPy] - 0.5) + t.states[1].back()[kV], 1.5);
}

TEST(Simulator, NeutralObstacleIgnoresTheEgo) {
  Simulator sim(test::testConfig(), nullptr);
  SimulationOptions opt;
  opt.behavior = ObstacleBehavior::Neutral;
  opt.steps = 30;
  Scenario a = scenarioFile("scenario1.json");
  Scenario b = a;
  b.ego.initial[kV] = 3.0;  // a different ego, far behind
  b.ego.v_ref = 5.0;
  const auto ta = fromLog(sim.run(a, EgoPolicy{}, opt));
  const auto tb = fromLog(sim.run(b, EgoPolicy{}, opt));
  double ego_diff = 0.0;
  for (size_t k = 0; k < ta.states[1].size(); ++k) {
    EXPECT_LT((ta.states[1][k] - tb.states[1][k]).norm(), 1e-9) << "step " << k;
    ego_diff = std::max(ego_diff, (ta.states[0][k] - tb.states[0][k]).norm());
  }
  EXPECT_GT(ego_diff, 1.0);
  // It drives towards its goal: faster than it started.
  EXPECT_GT(ta.states[1].back()[kV], a.obstacles[0].initial[kV] + 1.0);
}

TEST(Simulator, RunsAreDeterministicForASeed) {
  Simulator sim(test::testConfig(), nullptr);
  Scenario s = scenarioFile("data_case2.json");
  s.noise.position = 0.05;
  s.noise.speed = 0.1;
  SimulationOptions opt;
  opt.steps = 20;
  auto run = [&](std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    opt.seed = seed;
    EgoPolicy ego;
    ego.non_reactive = true;
    return fromLog(sim.run(sampleScenario(s, rng), ego, opt)).states;
  };
  const auto first = run(3), again = run(3), other = run(4);
  ASSERT_EQ(first.size(), 3u);
  for (size_t a = 0; a < first.size(); ++a)
    for (size_t k = 0; k < first[a].size(); ++k) EXPECT_EQ(first[a][k], again[a][k]);
  EXPECT_NE(first[1][0], other[1][0]) << "another seed draws other initial conditions";
}

TEST(Simulator, TornLastLineIsSkippedAndCounted) {
  Simulator sim(test::testConfig(), nullptr);
  SimulationOptions opt;
  opt.steps = 3;
  const std::string text = episodeLogText(sim.run(scenarioFile("scenario1.json"), {}, opt));
  const JsonLines torn = parseJsonLines(text.substr(0, text.size() - 20), "log");
  EXPECT_EQ(torn.torn_lines, 1);
  EXPECT_EQ(torn.records.size(), 4u);  // header + 3 steps; the summary was torn
  EXPECT_THROW(parseJsonLines("{\"record\": \"header\"}\nnot json\n{}\n", "log"), FieldError);
}

TEST(Simulator, CmpcWithoutAModelIsRefused) {
  Simulator sim(test::testConfig(), nullptr);
  EgoPolicy ego;
  ego.planner = PlannerKind::Drcmpc;
  EXPECT_THROW(sim.run(scenarioFile("scenario1.json"), ego, {}), std::invalid_argument);
}

// The seam drcmpc-client drive plans through: a plan source that answers with a planner of the
// same configuration gives the episode of the Simulator's own planner, and it sees exactly the
// request the Simulator would have given its planner.
TEST(Simulator, PlanSourceReplacesTheEgoPlannerAndSeesItsRequests) {
  Simulator sim(test::testConfig(), nullptr);
  SimulationOptions opt;
  opt.steps = 8;
  opt.behavior = ObstacleBehavior::Adversarial;
  const Scenario s = scenarioFile("scenario1.json");
  const Episode local = sim.run(s, EgoPolicy{}, opt);

  PlannerSuite remote_planner(test::testConfig(), nullptr);
  std::vector<PlanRequest> seen;
  EgoPolicy ego;
  ego.plan_source = [&](const PlanRequest& r) {
    seen.push_back(r);
    PlanResponse out = remote_planner.plan(r);
    out.model_name = "remote-model";  // as a service names its model
    out.model_version = 4;
    return out;
  };
  const Episode remote = sim.run(s, ego, opt);
  ASSERT_EQ(remote.steps.size(), local.steps.size());
  ASSERT_EQ(seen.size(), local.steps.size());
  for (size_t k = 0; k < local.steps.size(); ++k) {
    EXPECT_EQ(toJson(seen[k]), toJson(local.steps[k].request)) << "step " << k;
    for (size_t a = 0; a < local.steps[k].states.size(); ++a)
      EXPECT_EQ(remote.steps[k].states[a], local.steps[k].states[a]) << "step " << k;
  }
  EXPECT_EQ(remote.summary.final_states, local.summary.final_states);
  EXPECT_EQ(remote.planner, "nmpc");
  EXPECT_EQ(remote.model_name, "remote-model");
  EXPECT_EQ(remote.model_version, 4);

  // A failing source ends the episode with its exception.
  EgoPolicy failing;
  failing.plan_source = [](const PlanRequest&) -> PlanResponse {
    throw std::runtime_error("unreachable");
  };
  EXPECT_THROW(sim.run(s, failing, opt), std::runtime_error);
  // It plans for the planner kinds, not for the non-reactive or constant-velocity egos.
  failing.constant_velocity = true;
  EXPECT_THROW(sim.run(s, failing, opt), std::invalid_argument);
}

// A remote DRCMPC needs no local model: the service has it.
TEST(Simulator, PlanSourceNeedsNoLocalModelForDrcmpc) {
  Simulator sim(test::testConfig(), nullptr);
  PlannerSuite nmpc_planner(test::testConfig(), nullptr);
  EgoPolicy ego;
  ego.planner = PlannerKind::Drcmpc;
  ego.plan_source = [&](const PlanRequest& r) {
    EXPECT_EQ(r.planner, "drcmpc");
    PlanRequest nmpc = r;
    nmpc.planner = "nmpc";
    return nmpc_planner.plan(nmpc);
  };
  SimulationOptions opt;
  opt.steps = 2;
  EXPECT_EQ(sim.run(scenarioFile("scenario1.json"), ego, opt).steps.size(), 2u);
}

// The least ego-obstacle distance over an episode, recomputed from its recorded true states (every
// step and the final states), not from the simulator's summary.
double leastDistanceFromStates(const Episode& e) {
  double least = std::numeric_limits<double>::infinity();
  auto over = [&least](const std::vector<State>& states) {
    for (size_t i = 1; i < states.size(); ++i)
      least = std::min(least, (states[i].head<2>() - states[0].head<2>()).norm());
  };
  for (const StepRecord& step : e.steps) over(step.states);
  over(e.summary.final_states);
  return least;
}

// Claim 1 (docs/problem.md section 8), adversarial obstacle: the paper has NMPC break the safety
// distance and DRCMPC keep it. Both distances are recomputed from the episodes' states and
// checked against the summaries. What this build does is asserted: DRCMPC keeps sqrt(d_safe) in
// every state of the episode; NMPC, here, keeps it too (docs/design.md records the numbers and
// the study's claim 1a judges it over many runs, "does not hold"), so the test asserts that
// outcome and fails the day NMPC starts breaking the distance, when claim 1a's text, README and
// this test must change together.
TEST(Simulator, ScenarioOneAdversarialNmpcAndDrcmpcMinimumDistances) {
  auto model = test::fixtureCkme();
  Simulator sim(test::testConfig(), model);
  SimulationOptions opt;
  opt.behavior = ObstacleBehavior::Adversarial;
  const Scenario s = scenarioFile("scenario1.json");
  EgoPolicy nmpc, dr;
  dr.planner = PlannerKind::Drcmpc;
  const Episode en = sim.run(s, nmpc, opt);
  const Episode ed = sim.run(s, dr, opt);
  const double threshold = std::sqrt(s.d_safe);
  const double dn = leastDistanceFromStates(en), dd = leastDistanceFromStates(ed);
  std::printf(
      "Scenario I adversarial: min distance NMPC %.3f m, DRCMPC %.3f m (sqrt(d_safe) %.3f)\n", dn,
      dd, threshold);
  ASSERT_EQ(en.steps.size(), 80u);
  ASSERT_EQ(ed.steps.size(), 80u);
  // The summaries say what the states say.
  EXPECT_NEAR(en.summary.min_distance[0], dn, 1e-12);
  EXPECT_NEAR(ed.summary.min_distance[0], dd, 1e-12);
  EXPECT_EQ(en.summary.violation, dn < threshold - kViolationTolerance);
  EXPECT_EQ(ed.summary.violation, dd < threshold - kViolationTolerance);
  // DRCMPC keeps the safety distance.
  EXPECT_GE(dd, threshold - kViolationTolerance);
  // NMPC, in this build, does not break it (see above): the paper's claim does not hold here.
  EXPECT_GE(dn, threshold - kViolationTolerance);
}

}  // namespace
}  // namespace drcmpc
