// The claims of docs/problem.md section 8 judged from rows (study/claims.h): each part can hold or
// fail, depending only on the data; and the statistics they use.
#include <gtest/gtest.h>

#include <cmath>

#include "study/claims.h"
#include "study/stats.h"
#include "study/text_format.h"

namespace drcmpc {
namespace {

StudyConfig twoScenarios() {
  StudyConfig c;
  for (const char* label : {"I", "II"}) {
    StudyScenario s;
    s.label = label;
    s.scenario.name = std::string("scenario") + (label == std::string("I") ? "1" : "2");
    s.scenario.d_safe = 0.5;
    c.scenarios.push_back(s);
  }
  c.planners = {PlannerKind::Nmpc, PlannerKind::Cmpc, PlannerKind::Drcmpc};
  c.epsilons = {0.1, 0.4, 0.8};
  c.behaviors = {ObstacleBehavior::Neutral};
  return c;
}

const PlannerSetting kNmpc = PlannerSetting::baseline(PlannerKind::Nmpc);
const PlannerSetting kCmpc = PlannerSetting::baseline(PlannerKind::Cmpc);
PlannerSetting dr(double epsilon) { return PlannerSetting::drcmpc(epsilon); }
PlannerSetting reach(double epsilon) {
  return PlannerSetting::drcmpc(epsilon, DrSupport::Reachable);
}

RunRow row(const std::string& scenario, const PlannerSetting& setting, int run, double distance,
           std::optional<double> lane_change = std::nullopt) {
  RunRow r;
  r.scenario = scenario;
  r.setting = setting;
  r.behavior = "neutral";
  r.run = run;
  r.d_safe = 0.5;
  r.min_distance = {distance};
  r.min_distance_any = distance;
  r.violation = distance < std::sqrt(0.5);
  r.lane_change_t = lane_change;
  return r;
}

const ClaimResult& claim(const std::vector<ClaimResult>& all, const std::string& id) {
  for (const ClaimResult& c : all)
    if (c.id == id) return c;
  throw std::runtime_error("no claim " + id);
}

// The evidence and report texts are formatted without a fixed buffer: a long one is whole.
TEST(TextFormat, ALongTextIsNeverCutOff) {
  const std::string long_name(5000, 'x');
  const std::string text = formatted("%s: %.3f m, %d runs", long_name.c_str(), 1.25, 7);
  EXPECT_EQ(text, long_name + ": 1.250 m, 7 runs");
  EXPECT_EQ(formatted("%s", ""), "");
}

TEST(Stats, SpearmanAndLinearFit) {
  EXPECT_DOUBLE_EQ(spearman({1, 2, 3, 4}, {10, 20, 25, 100}), 1.0);  // monotone, not linear
  EXPECT_DOUBLE_EQ(spearman({1, 2, 3}, {3, 2, 1}), -1.0);
  // One adjacent swap in 5 points: 1 - 6 * 2 / (5 * 24) = 0.9.
  EXPECT_NEAR(spearman({1, 2, 3, 4, 5}, {1, 3, 2, 4, 5}), 0.9, 1e-12);
  EXPECT_DOUBLE_EQ(spearman({1, 2, 3}, {5, 5, 5}), 0.0);
  const LinearFit f = linearFit({8, 16, 32}, {10, 18, 34});  // y = 2 + x
  EXPECT_NEAR(f.slope, 1.0, 1e-12);
  EXPECT_NEAR(f.intercept, 2.0, 1e-12);
  EXPECT_NEAR(f.r2, 1.0, 1e-12);
}

TEST(Claims, ScenarioOneHoldsOrFailsWithTheNominalRuns) {
  const StudyConfig c = twoScenarios();
  // NMPC collides, CMPC keeps 0.8 m (margin 0.09 m), DRCMPC 1.2 m and starts first.
  std::vector<RunRow> rows = {row("scenario1", kNmpc, kNominalRun, 0.5, 0.6),
                              row("scenario1", kCmpc, kNominalRun, 0.8, 0.5),
                              row("scenario1", dr(0.1), kNominalRun, 1.2, 0.3)};
  auto v = evaluateClaims(c, rows, {});
  for (const char* id : {"1a", "1b", "1c", "1d"})
    EXPECT_EQ(claim(v, id).verdict, Verdict::Holds) << id << ": " << claim(v, id).evidence;
  EXPECT_EQ(claim(v, "2a").verdict, Verdict::NotEvaluated) << "no Scenario II runs";

  rows[0] = row("scenario1", kNmpc, kNominalRun, 0.9, 0.6);     // NMPC avoids
  rows[1] = row("scenario1", kCmpc, kNominalRun, 1.5, 0.5);     // CMPC by far
  rows[2] = row("scenario1", dr(0.1), kNominalRun, 1.2, 0.55);  // not the largest, late
  v = evaluateClaims(c, rows, {});
  for (const char* id : {"1a", "1b", "1c", "1d"})
    EXPECT_EQ(claim(v, id).verdict, Verdict::DoesNotHold) << id << ": " << claim(v, id).evidence;
}

TEST(Claims, MinimumDistanceGrowsWithEpsilonOnlyWhenTheMediansDo) {
  const StudyConfig c = twoScenarios();
  auto sweep = [&](double a, double b, double d) {
    std::vector<RunRow> rows;
    for (int r = 0; r < 3; ++r) {
      rows.push_back(row("scenario1", dr(0.1), r, a + 0.01 * r));
      rows.push_back(row("scenario1", dr(0.4), r, b + 0.01 * r));
      rows.push_back(row("scenario1", dr(0.8), r, d + 0.01 * r));
    }
    return claim(evaluateClaims(c, rows, {}), "3a");
  };
  EXPECT_EQ(sweep(0.8, 0.9, 1.1).verdict, Verdict::Holds) << sweep(0.8, 0.9, 1.1).evidence;
  EXPECT_EQ(sweep(1.1, 0.9, 0.8).verdict, Verdict::DoesNotHold);
  EXPECT_EQ(sweep(0.8, 1.1, 0.9).verdict, Verdict::DoesNotHold);  // rho 0.5
}

TEST(Claims, EachSupportGetsItsOwnClaims) {
  StudyConfig c = twoScenarios();
  c.supports = {DrSupport::Samples, DrSupport::Reachable};
  std::vector<RunRow> rows;
  for (int r = 0; r < 3; ++r) {
    // The samples' sweep is flat, the reachable one grows.
    rows.push_back(row("scenario1", dr(0.1), r, 0.9 + 0.01 * r));
    rows.push_back(row("scenario1", dr(0.4), r, 0.9 + 0.01 * r));
    rows.push_back(row("scenario1", dr(0.8), r, 0.9 + 0.01 * r));
    rows.push_back(row("scenario1", reach(0.1), r, 0.8 + 0.01 * r));
    rows.push_back(row("scenario1", reach(0.4), r, 0.9 + 0.01 * r));
    rows.push_back(row("scenario1", reach(0.8), r, 1.1 + 0.01 * r));
  }
  const auto v = evaluateClaims(c, rows, {});
  EXPECT_EQ(claim(v, "3a [samples]").verdict, Verdict::DoesNotHold);
  EXPECT_EQ(claim(v, "3a [reachable]").verdict, Verdict::Holds)
      << claim(v, "3a [reachable]").evidence;
  EXPECT_THROW(claim(v, "3a"), std::runtime_error);
}

// The claims pick runs by their structured setting: the samples' and the reachable support's
// runs of one epsilon are never mixed, and a run whose label reads like a study setting but whose
// setting is another is not that setting's run.
TEST(Claims, RunsAreSelectedByTheirSettingNotTheirLabel) {
  StudyConfig c = twoScenarios();
  c.supports = {DrSupport::Samples, DrSupport::Reachable};
  // Nominal runs: the samples' DRCMPC keeps the largest margin, the reachable one collides.
  std::vector<RunRow> rows = {row("scenario1", kNmpc, kNominalRun, 0.5, 0.6),
                              row("scenario1", kCmpc, kNominalRun, 0.8, 0.5),
                              row("scenario1", dr(0.1), kNominalRun, 1.2, 0.3),
                              row("scenario1", reach(0.1), kNominalRun, 0.6, 0.3)};
  // Monte Carlo runs with paths: one reachable run stays behind the obstacle all episode.
  auto run = [](const PlannerSetting& p, int id, double ego_speed) {
    RunRow r = row("scenario1", p, id, 0.9);
    r.obstacle_paths.assign(1, {});
    for (int k = 0; k <= 20; ++k) {
      r.ego_path.emplace_back(ego_speed * k, 0.5);
      r.obstacle_paths[0].emplace_back(10.0 + k, 0.5);
    }
    return r;
  };
  for (int id = 0; id < 2; ++id) {
    rows.push_back(run(dr(0.1), id, 2.0));
    rows.push_back(run(reach(0.1), id, id == 0 ? 1.0 : 2.0));
  }
  auto v = evaluateClaims(c, rows, {});
  EXPECT_EQ(claim(v, "1c [samples]").verdict, Verdict::Holds) << claim(v, "1c [samples]").evidence;
  EXPECT_EQ(claim(v, "1c [reachable]").verdict, Verdict::DoesNotHold)
      << claim(v, "1c [reachable]").evidence;
  EXPECT_EQ(claim(v, "6b [samples]").verdict, Verdict::Holds) << claim(v, "6b [samples]").evidence;
  const ClaimResult& behind = claim(v, "6b [reachable]");
  EXPECT_EQ(behind.verdict, Verdict::DoesNotHold);
  EXPECT_NE(behind.evidence.find("1 of 2 runs stay behind: drcmpc-reach-e0.1/neutral: 1"),
            std::string::npos)
      << behind.evidence;

  // Labels that collide: 0.1 + 1e-9 is named "drcmpc-e0.1" too (%g), but it is not the study's
  // epsilon 0.1, so its colliding nominal run is not the samples' DRCMPC at 0.1.
  const PlannerSetting near = dr(0.1 + 1e-9);
  ASSERT_EQ(near.name(), dr(0.1).name());
  rows[2] = row("scenario1", near, kNominalRun, 0.4, 0.3);
  v = evaluateClaims(c, rows, {});
  EXPECT_EQ(claim(v, "1c [samples]").verdict, Verdict::NotEvaluated)
      << claim(v, "1c [samples]").evidence;
}

TEST(Claims, CalibratedRadiusNeedsNoViolationAndFewerThanNmpcWhenAdversarial) {
  StudyConfig c = twoScenarios();
  c.epsilon_model = true;
  c.behaviors = {ObstacleBehavior::Neutral, ObstacleBehavior::Adversarial};
  auto with = [](RunRow r, const char* behavior) {
    r.behavior = behavior;
    return r;
  };
  std::vector<RunRow> rows;
  for (int r = 0; r < 4; ++r) {
    rows.push_back(row("scenario1", PlannerSetting::calibrated(), r, 0.9));
    rows.push_back(
        with(row("scenario1", PlannerSetting::calibrated(), r, r == 0 ? 0.5 : 0.9), "adversarial"));
    rows.push_back(with(row("scenario1", kNmpc, r, r < 2 ? 0.5 : 0.9), "adversarial"));
  }
  EXPECT_EQ(claim(evaluateClaims(c, rows, {}), "6a").verdict, Verdict::Holds)
      << claim(evaluateClaims(c, rows, {}), "6a").evidence;
  rows.push_back(row("scenario1", PlannerSetting::calibrated(), 9, 0.6));  // one neutral violation
  EXPECT_EQ(claim(evaluateClaims(c, rows, {}), "6a").verdict, Verdict::DoesNotHold);
  c.epsilon_model = false;
  EXPECT_EQ(claim(evaluateClaims(c, rows, {}), "6a").verdict, Verdict::NotEvaluated);
}

TEST(Claims, ARunThatNeverGetsAheadOfTheObstacleFailsGetsPast) {
  const StudyConfig c = twoScenarios();
  // The ego starts 10 m behind an obstacle at 1 m/s; at 2 m/s it is past it at t = 10 s.
  auto run = [](int id, double ego_speed) {
    RunRow r = row("scenario1", dr(0.1), id, 0.9);
    r.obstacle_paths.assign(1, {});
    for (int k = 0; k <= 20; ++k) {
      r.ego_path.emplace_back(ego_speed * k, 0.5);
      r.obstacle_paths[0].emplace_back(10.0 + k, 0.5);
    }
    return r;
  };
  std::vector<RunRow> rows = {run(0, 2.0), run(1, 2.0)};
  EXPECT_EQ(claim(evaluateClaims(c, rows, {}), "6b").verdict, Verdict::Holds)
      << claim(evaluateClaims(c, rows, {}), "6b").evidence;
  rows.push_back(run(2, 1.0));  // keeps its distance behind the obstacle
  const ClaimResult stuck = claim(evaluateClaims(c, rows, {}), "6b");
  EXPECT_EQ(stuck.verdict, Verdict::DoesNotHold);
  EXPECT_NE(stuck.evidence.find("1 of 3 runs stay behind"), std::string::npos) << stuck.evidence;
  // Without paths (rows read without their detail) it is not judged.
  for (RunRow& r : rows) r.ego_path.clear();
  EXPECT_EQ(claim(evaluateClaims(c, rows, {}), "6b").verdict, Verdict::NotEvaluated);
}

TEST(Claims, NmpcHoversAndCmpcIsSlightlyAbove) {
  const StudyConfig c = twoScenarios();
  std::vector<RunRow> rows;
  for (int r = 0; r < 4; ++r) {
    rows.push_back(row("scenario1", kNmpc, r, 0.66 + 0.03 * r));  // median 0.705
    rows.push_back(row("scenario1", kCmpc, r, 0.80 + 0.03 * r));  // median 0.845
  }
  auto v = evaluateClaims(c, rows, {});
  EXPECT_EQ(claim(v, "3b").verdict, Verdict::Holds) << claim(v, "3b").evidence;
  EXPECT_EQ(claim(v, "3c").verdict, Verdict::Holds) << claim(v, "3c").evidence;
  // "Above NMPC's median" is strict: CMPC's runs equal to NMPC's (both above the threshold and
  // within its band) are not above it.
  std::vector<RunRow> tied;
  for (int r = 0; r < 4; ++r)
    for (const PlannerSetting& s : {kNmpc, kCmpc})
      tied.push_back(row("scenario1", s, r, 0.75 + 0.03 * r));  // both medians 0.795
  v = evaluateClaims(c, tied, {});
  EXPECT_EQ(claim(v, "3b").verdict, Verdict::Holds) << claim(v, "3b").evidence;
  EXPECT_EQ(claim(v, "3c").verdict, Verdict::DoesNotHold) << claim(v, "3c").evidence;
  for (RunRow& r : rows) r.min_distance_any = *r.min_distance_any + 1.0;
  v = evaluateClaims(c, rows, {});
  EXPECT_EQ(claim(v, "3b").verdict, Verdict::DoesNotHold);
  EXPECT_EQ(claim(v, "3c").verdict, Verdict::DoesNotHold);
}

TEST(Claims, MmdClaimNeedsAnOrderOfMagnitude) {
  const StudyConfig c = twoScenarios();
  auto mmdRow = [](const char* a, const char* b, double mmd) {
    MmdRow m;
    m.scenario = "scenario1";
    m.behavior_a = a;
    m.behavior_b = b;
    m.estimate.mmd_biased = mmd;
    return m;
  };
  std::vector<MmdRow> t = {mmdRow("neutral", "neutral", 0.01),
                           mmdRow("adversarial", "adversarial", 0.02),
                           mmdRow("neutral", "adversarial", 0.5)};
  EXPECT_EQ(claim(evaluateClaims(c, {}, t), "4").verdict, Verdict::Holds);
  t[2].estimate.mmd_biased = 0.15;  // 7.5 times the largest same-behaviour value
  EXPECT_EQ(claim(evaluateClaims(c, {}, t), "4").verdict, Verdict::DoesNotHold);
  EXPECT_EQ(claim(evaluateClaims(c, {}, {}), "4").verdict, Verdict::NotEvaluated);
}

TEST(Claims, ComputationClaimsReadTheSolveTimes) {
  StudyConfig c = twoScenarios();
  auto timed = [](RunRow r, std::vector<double> ms) {
    r.solve_ms_steps = std::move(ms);
    return r;
  };
  std::vector<RunRow> rows = {timed(row("scenario1", kNmpc, 0, 1), {5, 6, 7}),
                              timed(row("scenario1", kCmpc, 0, 1), {8, 9, 10}),
                              timed(row("scenario1", dr(0.1), 0, 1), {40, 50, 60}),
                              timed(row("scenario1", dr(0.4), 0, 1), {60, 70, 80}),
                              timed(row("scenario1", dr(0.8), 0, 1), {90, 95, 99})};
  auto v = evaluateClaims(c, rows, {});
  EXPECT_EQ(claim(v, "5a").verdict, Verdict::Holds) << claim(v, "5a").evidence;
  EXPECT_EQ(claim(v, "5b").verdict, Verdict::Holds) << claim(v, "5b").evidence;
  EXPECT_EQ(claim(v, "5c").verdict, Verdict::NotEvaluated) << "no N_s sweep";
  rows[4].solve_ms_steps = {7, 7, 7};  // cheaper than CMPC at eps 0.8
  v = evaluateClaims(c, rows, {});
  EXPECT_EQ(claim(v, "5a").verdict, Verdict::DoesNotHold);
  EXPECT_EQ(claim(v, "5b").verdict, Verdict::DoesNotHold);

  c.ns_sweep.samples = {8, 16, 32};
  c.ns_sweep.epsilon = 0.1;
  c.ns_sweep.scenario = "I";
  auto sweepRow = [&](int ns, std::vector<double> ms) {
    return timed(row("scenario1", PlannerSetting::nsSweep(0.1, ns), 0, 1), std::move(ms));
  };
  rows.push_back(sweepRow(8, {20, 21, 22}));
  rows.push_back(sweepRow(16, {29, 30, 31}));
  rows.push_back(sweepRow(32, {49, 50, 51}));  // median 21, 30, 50: 2.5 ms per sample, R^2 ~1
  EXPECT_EQ(claim(evaluateClaims(c, rows, {}), "5c").verdict, Verdict::Holds);
  rows.back().solve_ms_steps = {5, 5, 5};  // falls at N_s = 32
  EXPECT_EQ(claim(evaluateClaims(c, rows, {}), "5c").verdict, Verdict::DoesNotHold);
}

// The dial's claims per setting (evaluateDialClaims), on a study with a main cell at epsilon 0.5
// (6 runs) and a dial of 0, 0.2, 0.5 with 3 runs per cell.
StudyConfig dialStudy() {
  StudyConfig c = twoScenarios();
  c.runs = 6;
  c.epsilons = {0.5};
  c.dial.epsilons = {0.0, 0.2, 0.5};
  c.dial.runs = 3;
  c.behaviors = {ObstacleBehavior::Neutral, ObstacleBehavior::Cooperative,
                 ObstacleBehavior::Adversarial};
  return c;
}

PlannerSetting dialAt(double e) { return PlannerSetting::dial(e, DrSupport::Samples, "", ""); }

const ClaimResult& dialClaim(const std::vector<ClaimResult>& all, const std::string& id,
                             std::optional<double> epsilon) {
  for (const ClaimResult& c : all)
    if (c.id == id && c.epsilon == epsilon && c.line == "samples, study model") return c;
  throw std::runtime_error("no dial claim " + id);
}

TEST(DialClaims, GrowsWithEpsilonComparesTheSameRunsAtEveryEpsilon) {
  const StudyConfig c = dialStudy();
  ASSERT_EQ(dialLines(c).size(), 1u);
  EXPECT_EQ(commonRuns(c, {dialAt(0.0), dialAt(0.2), dialAt(0.5)}), 3);
  auto rowsWith = [&](double at0, double at02, double at05, double extra) {
    std::vector<RunRow> rows;
    for (int r = 0; r < 3; ++r) {
      rows.push_back(row("scenario1", dialAt(0.0), r, at0 + 0.01 * r));
      rows.push_back(row("scenario1", dialAt(0.2), r, at02 + 0.01 * r));
      rows.push_back(row("scenario1", dialAt(0.5), r, at05 + 0.01 * r));
    }
    // The main cell's runs 3-5, which the dial's other epsilons do not have.
    for (int r = 3; r < 6; ++r) rows.push_back(row("scenario1", dialAt(0.5), r, extra));
    return rows;
  };
  // Over runs 0-2 the medians grow (1.0, 1.1, 1.2); all six runs at 0.5 would give 0.65.
  const auto grows = evaluateDialClaims(c, rowsWith(1.0, 1.1, 1.2, 0.1));
  EXPECT_EQ(dialClaim(grows, "3a", std::nullopt).verdict, Verdict::Holds)
      << dialClaim(grows, "3a", std::nullopt).evidence;
  // The main claim 3a runs over the same sweep, with the same common runs.
  EXPECT_EQ(claim(evaluateClaims(c, rowsWith(1.0, 1.1, 1.2, 0.1), {}), "3a").verdict,
            Verdict::Holds);
  const auto falls = evaluateDialClaims(c, rowsWith(1.2, 1.1, 1.0, 5.0));
  EXPECT_EQ(dialClaim(falls, "3a", std::nullopt).verdict, Verdict::DoesNotHold);
  const auto flat_then_down = evaluateDialClaims(c, rowsWith(1.0, 1.2, 1.1, 5.0));  // rho 0.5
  EXPECT_EQ(dialClaim(flat_then_down, "3a", std::nullopt).verdict, Verdict::DoesNotHold);
}

TEST(DialClaims, GetsPastAndViolationsAreJudgedAtEachEpsilon) {
  const StudyConfig c = dialStudy();
  auto run = [](const PlannerSetting& p, int id, double ego_speed, const char* behavior,
                double distance) {
    RunRow r = row("scenario1", p, id, distance);
    r.behavior = behavior;
    r.obstacle_paths.assign(1, {});
    for (int k = 0; k <= 20; ++k) {
      r.ego_path.emplace_back(ego_speed * k, 0.5);
      r.obstacle_paths[0].emplace_back(10.0 + k, 0.5);
    }
    return r;
  };
  std::vector<RunRow> rows;
  for (int r = 0; r < 3; ++r) {
    rows.push_back(run(dialAt(0.0), r, 2.0, "neutral", 0.9));
    rows.push_back(run(dialAt(0.0), r, 2.0, "adversarial", r == 0 ? 0.5 : 0.9));
    rows.push_back(run(dialAt(0.2), r, 2.0, "cooperative", r == 1 ? 0.6 : 0.9));
    rows.push_back(run(dialAt(0.5), r, r == 2 ? 1.0 : 2.0, "neutral", 1.2));
  }
  const auto v = evaluateDialClaims(c, rows);
  // 6b: at 0.5 one run keeps behind the obstacle; at 0 and 0.2 every run gets past.
  EXPECT_EQ(dialClaim(v, "6b", 0.0).verdict, Verdict::Holds);
  EXPECT_EQ(dialClaim(v, "6b", 0.2).verdict, Verdict::Holds);
  EXPECT_EQ(dialClaim(v, "6b", 0.5).verdict, Verdict::DoesNotHold)
      << dialClaim(v, "6b", 0.5).evidence;
  // V: a violation with a cooperative obstacle at 0.2 counts; an adversarial one at 0 does not.
  EXPECT_EQ(dialClaim(v, "V", 0.0).verdict, Verdict::Holds) << dialClaim(v, "V", 0.0).evidence;
  EXPECT_EQ(dialClaim(v, "V", 0.2).verdict, Verdict::DoesNotHold);
  EXPECT_NE(dialClaim(v, "V", 0.2).evidence.find("I/cooperative: 1 of 3"), std::string::npos)
      << dialClaim(v, "V", 0.2).evidence;
  EXPECT_EQ(dialClaim(v, "V", 0.5).verdict, Verdict::Holds);
}

TEST(DialClaims, LargestMarginIsJudgedOnEachEpsilonsNominalRun) {
  const StudyConfig c = dialStudy();
  std::vector<RunRow> rows = {row("scenario1", kNmpc, kNominalRun, 0.6),
                              row("scenario1", kCmpc, kNominalRun, 0.8),
                              row("scenario1", dialAt(0.0), kNominalRun, 0.75),
                              row("scenario1", dialAt(0.2), kNominalRun, 1.0)};
  const auto v = evaluateDialClaims(c, rows);
  EXPECT_EQ(dialClaim(v, "1c", 0.0).verdict, Verdict::DoesNotHold);  // below CMPC's 0.8
  EXPECT_EQ(dialClaim(v, "1c", 0.2).verdict, Verdict::Holds) << dialClaim(v, "1c", 0.2).evidence;
  EXPECT_EQ(dialClaim(v, "1c", 0.5).verdict, Verdict::NotEvaluated);  // no nominal run
  rows.push_back(row("scenario1", dialAt(0.5), kNominalRun, 0.5));    // a violation
  EXPECT_EQ(dialClaim(evaluateDialClaims(c, rows), "1c", 0.5).verdict, Verdict::DoesNotHold);
}

// A line per (model, planner configuration, support); a model's runs are not another's.
TEST(DialClaims, EachLineIsJudgedOnItsOwnRuns) {
  StudyConfig c = dialStudy();
  c.dial.models = {DialModel{"ns64", {}, std::nullopt, {}}};
  c.dial.models[0].model.kind = ModelReference::Kind::Fixture;
  const std::vector<DialLine> lines = dialLines(c);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[1].title(), "samples, model ns64");
  std::vector<RunRow> rows;
  for (int r = 0; r < 3; ++r)
    for (double e : {0.0, 0.2, 0.5}) {
      rows.push_back(row("scenario1", dialAt(e), r, 1.0 + e));       // grows
      rows.push_back(row("scenario1", lines[1].at(e), r, 1.0 - e));  // falls
    }
  const auto v = evaluateDialClaims(c, rows);
  int judged = 0;
  for (const ClaimResult& r : v)
    if (r.id == "3a") {
      ++judged;
      EXPECT_EQ(r.verdict, r.line == "samples, study model" ? Verdict::Holds : Verdict::DoesNotHold)
          << r.line << ": " << r.evidence;
    }
  EXPECT_EQ(judged, 2);
}

// S: the dial's largest epsilon against the saturation radius the responses reported.
TEST(DialClaims, PastSaturationComparesTheLargestEpsilonWithTheReportedRadius) {
  const StudyConfig c = dialStudy();
  std::vector<RunRow> rows;
  for (int r = 0; r < 3; ++r)
    for (double e : {0.0, 0.2, 0.5}) rows.push_back(row("scenario1", dialAt(e), r, 1.0));
  EXPECT_EQ(dialClaim(evaluateDialClaims(c, rows), "S", std::nullopt).verdict,
            Verdict::NotEvaluated);
  for (RunRow& r : rows) r.saturation_radius_median = 0.3 + 0.01 * r.run;
  const ClaimResult past = dialClaim(evaluateDialClaims(c, rows), "S", std::nullopt);
  EXPECT_EQ(past.verdict, Verdict::Holds) << past.evidence;
  EXPECT_NE(past.evidence.find("median 0.310"), std::string::npos) << past.evidence;
  for (RunRow& r : rows) r.saturation_radius_median = 0.6;
  EXPECT_EQ(dialClaim(evaluateDialClaims(c, rows), "S", std::nullopt).verdict,
            Verdict::DoesNotHold);
}

}  // namespace
}  // namespace drcmpc
