// Study configuration files, run enumeration, seeds and shards, rows and manifests.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "io/json_read.h"
#include "study/run_plan.h"
#include "study/run_row.h"
#include "study/study_config_json.h"
#include "study/study_manifest.h"

namespace drcmpc {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const std::string kStudies = std::string(DRCMPC_SOURCE_DIR) + "/config/studies";

json smokeJson() { return json_read::parseFile(kStudies + "/smoke.json"); }

TEST(StudyConfig, PaperStudyIsTheSpecsMonteCarlo) {
  const StudyConfig c = loadStudyConfig(kStudies + "/paper.json");
  ASSERT_EQ(c.scenarios.size(), 2u);
  EXPECT_EQ(c.runs, 25);
  EXPECT_EQ(c.steps, 80);
  // The epsilon sweep is the dial's (no main sweep besides the calibrated radius).
  EXPECT_TRUE(c.epsilons.empty());
  EXPECT_EQ(c.dial.epsilons, (std::vector<double>{0, 0.025, 0.05, 0.1, 0.15, 0.3}));
  EXPECT_EQ(c.figureEpsilon(), 0.1);
  EXPECT_EQ(c.model.kind, ModelReference::Kind::Store);
  EXPECT_EQ(c.model.name, "default");
  EXPECT_EQ(fs::path(c.model.path).filename(), "models");
  // Obstacle 2 of Scenario II: x ~ N(20, 1), v ~ N(1, 0.5^2) clipped at 0.
  const ObstacleRandomization& o2 = c.scenarios[1].scenario.randomize.obstacles.at(1);
  ASSERT_TRUE(o2.px && o2.v);
  EXPECT_EQ(o2.px->kind, Distribution::Kind::Normal);
  EXPECT_EQ(o2.px->mean, 20.0);
  EXPECT_EQ(o2.px->stddev, 1.0);
  EXPECT_EQ(o2.v->mean, 1.0);
  EXPECT_EQ(o2.v->stddev, 0.5);
  EXPECT_EQ(o2.v->lo, 0.0);
  std::vector<std::string> names;
  for (const PlannerSetting& p : c.settings())
    if (!p.ns) names.push_back(p.name());
  // DRCMPC at the calibrated radius on both supports, then the dial: each support at each of
  // its epsilons with the study's model, then with the N_s = 64 fixture; the samples' settings
  // keep their names.
  std::vector<std::string> expected = {"nmpc", "cmpc", "drcmpc-emodel", "drcmpc-reach-emodel"};
  for (const char* model : {"", "-mns64"})
    for (const char* support : {"", "-reach"})
      for (const char* e : {"0", "0.025", "0.05", "0.1", "0.15", "0.3"})
        expected.push_back(std::string("drcmpc") + support + "-e" + e + model);
  EXPECT_EQ(names, expected);
  // 2 scenarios x 4 settings x (3 behaviours x 25 runs + a nominal run), the N_s sweep's 4 x 3
  // runs, the study model's dial 2 scenarios x 12 settings x (3 x 6 + 1), the N_s = 64 dial in
  // Scenario I only: 12 settings x (3 x 4 + 1).
  EXPECT_EQ(enumerateRuns(c).size(), 608u + 12u + 456u + 156u);
  EXPECT_EQ(c.runsOf(PlannerSetting::calibrated(DrSupport::Reachable)), 25);
  EXPECT_EQ(c.runsOf(PlannerSetting::dial(0.4, DrSupport::Reachable, "", "")), 6);
  EXPECT_EQ(c.runsOf(PlannerSetting::dial(0.4, DrSupport::Samples, "ns64", "")), 4);
}

TEST(StudyConfig, SeedsAreCommonAcrossPlannersAndBehavioursAndDifferAcrossRuns) {
  const StudyConfig c = loadStudyConfig(kStudies + "/smoke.json");
  const std::vector<RunSpec> runs = enumerateRuns(c);
  std::map<std::pair<size_t, int>, std::set<std::uint64_t>> seeds;
  for (const RunSpec& r : runs) seeds[{r.scenario, r.run}].insert(r.seed);
  std::set<std::uint64_t> distinct;
  for (const auto& [where, s] : seeds) {
    EXPECT_EQ(s.size(), 1u) << "scenario " << where.first << " run " << where.second;
    distinct.insert(*s.begin());
  }
  EXPECT_EQ(distinct.size(), seeds.size());
  EXPECT_EQ(runSeed(7, "scenario1", 3), runSeed(7, "scenario1", 3));
  EXPECT_NE(runSeed(7, "scenario1", 3), runSeed(8, "scenario1", 3));

  // Run 0 draws its obstacle from N(10, 1) and N(1, 0.25) clipped at 0; the nominal run keeps
  // the scenario's (10, 0.5, 0, 1); every planner meets the same draw.
  const RunSpec* nominal = nullptr;
  std::vector<const RunSpec*> first;
  for (const RunSpec& r : runs) {
    if (r.scenario != 0) continue;
    if (r.nominal()) nominal = &r;
    if (r.run == 0) first.push_back(&r);
  }
  ASSERT_TRUE(nominal);
  ASSERT_GE(first.size(), 3u);
  EXPECT_EQ(runScenario(c, *nominal).obstacles[0].initial, State(10.0, 0.5, 0.0, 1.0));
  const State drawn = runScenario(c, *first[0]).obstacles[0].initial;
  EXPECT_NE(drawn[kPx], 10.0);
  EXPECT_GE(drawn[kV], 0.0);
  for (const RunSpec* r : first) EXPECT_EQ(runScenario(c, *r).obstacles[0].initial, drawn);
}

TEST(StudyConfig, ShardsPartitionTheRunsDeterministically) {
  const std::vector<RunSpec> runs = enumerateRuns(loadStudyConfig(kStudies + "/smoke.json"));
  for (int n : {1, 2, 3, 7, 100}) {
    std::multiset<std::string> keys;
    size_t lo = runs.size(), hi = 0;
    for (int k = 1; k <= n; ++k) {
      const std::vector<RunSpec> part =
          shardRuns(runs, parseShard(std::to_string(k) + "/" + std::to_string(n)));
      lo = std::min(lo, part.size());
      hi = std::max(hi, part.size());
      for (const RunSpec& r : part) keys.insert(r.key);
    }
    std::multiset<std::string> all;
    for (const RunSpec& r : runs) all.insert(r.key);
    EXPECT_EQ(keys, all) << "n = " << n;
    EXPECT_LE(hi - lo, 1u) << "n = " << n;
  }
  for (const char* bad : {"0/3", "4/3", "a/b", "3", "1/0", "-1/2", "1/2/3"})
    EXPECT_THROW(parseShard(bad), std::invalid_argument) << bad;
}

// A malformed configuration names the field it fails on.
TEST(StudyConfig, MalformedConfigurationsNameTheField) {
  struct Case {
    std::function<void(json&)> mutate;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](json& j) { j["format"] = "drcmpc-study/0"; }, "format"},
      {[](json& j) { j["runs"] = 0; }, "runs"},
      {[](json& j) { j["steps"] = "many"; }, "steps"},
      {[](json& j) { j["speed"] = 1; }, "speed"},
      {[](json& j) { j["seed"] = -3; }, "seed"},
      {[](json& j) {
         j["planners"] = {"nmpc", "mpc"};
       },
       "planners[1]"},
      {[](json& j) {
         j["planners"] = {"nmpc", "nmpc"};
       },
       "planners"},
      {[](json& j) {
         j["epsilons"] = {0.1, -0.2};
       },
       "epsilons[1]"},
      {[](json& j) { j["figure_epsilon"] = 0.3; }, "figure_epsilon"},
      {[](json& j) { j["behaviors"][2] = "sneaky"; }, "behaviors[2]"},
      {[](json& j) { j.erase("model"); }, "model"},
      {[](json& j) {
         j["model"] = {{"store", "models"}, {"name", "default@x"}};
       },
       "model.name"},
      {[](json& j) {
         j["model"] = {{"store", "models"}};
       },
       "model.name"},
      {[](json& j) {
         j["model"] = {{"file", "a.json"}, {"fixture", json::object()}};
       },
       "model"},
      {[](json& j) { j["scenarios"][1]["file"] = "../scenarios/nowhere.json"; },
       "scenarios[1].file"},
      {[](json& j) { j["scenarios"][0]["label"] = "II"; }, "scenarios[1].label"},
      {[](json& j) {
         j["scenarios"][0]["randomize"]["obstacles"][0]["px_m"]["normal"]["std"] = -1;
       },
       "scenarios[0].randomize.obstacles[0].px_m.normal.std"},
      {[](json& j) {
         j["scenarios"][0]["randomize"]["obstacles"].push_back({{"px_m", 3}});
       },
       "scenarios[0].randomize.obstacles"},
      {[](json& j) { j["scenarios"][0]["figure_behavior"] = "polite"; },
       "scenarios[0].figure_behavior"},
      {[](json& j) {
         j["mmd"] = {{"planners", {"drcmpc-e0.3"}}};
       },
       "mmd.planners[0]"},
      {[](json& j) {
         j["ns_sweep"] = {{"samples", {8, 16}}, {"scenario", "III"}};
       },
       "ns_sweep.scenario"},
      {[](json& j) {
         j["ns_sweep"] = {{"samples", {8, 0}}, {"scenario", "I"}};
       },
       "ns_sweep.samples[1]"},
      {[](json& j) { j["solver_deadline_s"] = 0; }, "solver_deadline_s"},
      {[](json& j) {
         j["dial"] = {{"epsilons", {0, 0.1}}, {"runs", 3}};
       },
       "dial.runs"},
      {[](json& j) {
         j["dial"] = {{"epsilons", {0, 0.2, 0.1}}};
       },
       "dial.epsilons[2]"},
      {[](json& j) {
         j["dial"] = {{"epsilons", {0, -0.1}}};
       },
       "dial.epsilons[1]"},
      {[](json& j) {
         j["dial"] = {{"epsilons", {0.1}}};
       },
       "dial.epsilons"},
      {[](json& j) {
         j["dial"] = {{"epsilons", {0, 0.1}}, {"supports", {"grid"}}};
       },
       "dial.supports[0]"},
      {[](json& j) {
         j["dial"] = {{"epsilons", {0, 0.1}}, {"span", 2}};
       },
       "dial.span"},
      {[](json& j) {
         j["dial"] = {{"epsilons", {0, 0.1}},
                      {"models", {{{"label", "n-64"}, {"fixture", {{"samples", 64}}}}}}};
       },
       "dial.models[0].label"},
      {[](json& j) {
         j["dial"] = {{"epsilons", {0, 0.1}},
                      {"models", {{{"label", "ns64"}, {"fixture", {{"samples", 0}}}}}}};
       },
       "dial.models[0].fixture.samples"},
      {[](json& j) {
         j["dial"] = {{"epsilons", {0, 0.1}}, {"models", {{{"label", "ns64"}}}}};
       },
       "dial.models[0]"},
      {[](json& j) {
         j["dial"] = {{"epsilons", {0, 0.1}},
                      {"models",
                       {{{"label", "ns64"}, {"fixture", json::object()}, {"scenarios", {"III"}}}}}};
       },
       "dial.models[0].scenarios[0]"},
      {[](json& j) {
         j["dial"] = {{"epsilons", {0, 0.1}},
                      {"models", {{{"label", "ns64"}, {"fixture", json::object()}, {"runs", 5}}}}};
       },
       "dial.models[0].runs"},
      {[](json& j) {
         j["dial"] = {{"epsilons", {0, 0.1}},
                      {"variants", {{{"label", "x"}, {"planner_config", {{"alpha", "high"}}}}}}};
       },
       "dial.variants[0].planner_config.alpha"},
      {[](json& j) {
         j["dial"] = {{"epsilons", {0, 0.1}},
                      {"variants", {{{"label", "x"}, {"planner_config", {{"no_such", 1}}}}}}};
       },
       "dial.variants[0].planner_config.no_such"},
      {[](json& j) {
         j["dial"] = {{"epsilons", {0, 0.1}}, {"variants", {{{"label", "x"}}}}};
       },
       "dial.variants[0].planner_config"},
      {[](json& j) {
         // "ns16" as a variant's label would name a setting like the N_s sweep's.
         j["ns_sweep"] = {{"samples", {16}}, {"scenario", "I"}, {"epsilon", 0.1}};
         j["dial"] = {{"epsilons", {0, 0.1}},
                      {"variants", {{{"label", "ns16"}, {"planner_config", json::object()}}}}};
       },
       "dial"},
      {[](json& j) {
         j["planners"] = {"nmpc", "cmpc"};
         j["dial"] = {{"epsilons", {0, 0.1}}};
       },
       "dial"},
      {[](json& j) {
         j["planner_config"] = {{"horizon", 0}};
       },
       "planner_config.horizon"},
  };
  for (const Case& c : cases) {
    json j = smokeJson();
    c.mutate(j);
    try {
      studyConfigFromJson(j, kStudies);
      ADD_FAILURE() << "accepted a configuration with a bad " << c.field << ": " << j.dump();
    } catch (const FieldError& e) {
      EXPECT_EQ(e.field(), c.field) << e.what();
    }
  }
}

TEST(StudyConfig, InlineFormReadsBackAsTheSameStudy) {
  const StudyConfig c = loadStudyConfig(kStudies + "/paper.json");
  const json once = toJson(c);
  const StudyConfig back = studyConfigFromJson(once, "/nowhere");
  EXPECT_EQ(toJson(back), once);
  EXPECT_EQ(enumerateRuns(back).size(), enumerateRuns(c).size());
}

// The dial: its cells cross models, planner configurations, supports and epsilons; a cell the
// main sweep runs is not run twice (and keeps the main sweep's runs); a dial-only cell has the
// dial's runs (or its model's), in its model's scenarios; a variant is the study's planner
// configuration with the override merged in.
TEST(StudyConfig, DialCrossesItsLinesAndReusesTheMainSweepsCells) {
  json j = smokeJson();
  j["planner_config"] = {{"v_ref", 12.0}};
  j["dial"] = {
      {"epsilons", {0, 0.1, 0.5}},
      {"supports", {"samples", "reachable"}},
      {"runs", 1},
      {"models", {{{"label", "ns16"}, {"fixture", {{"samples", 16}}}, {"scenarios", {"I"}}}}},
      {"variants", {{{"label", "a2"}, {"planner_config", {{"alpha", 0.2}}}}}}};
  const StudyConfig c = studyConfigFromJson(j, kStudies);
  // 2 models x 2 configurations x 2 supports x 3 epsilons, one of them the main sweep's.
  EXPECT_EQ(c.dialSettings().size(), 24u);
  const std::vector<PlannerSetting> all = c.settings();
  EXPECT_EQ(all.size(), 3u + 23u);
  const PlannerSetting main_cell = PlannerSetting::drcmpc(0.1);
  EXPECT_EQ(std::count(all.begin(), all.end(), main_cell), 1);
  EXPECT_EQ(PlannerSetting::dial(0.1, DrSupport::Samples, "", ""), main_cell);
  EXPECT_EQ(c.runsOf(main_cell), 2);
  EXPECT_EQ(c.runsOf(PlannerSetting::dial(0.5, DrSupport::Samples, "", "")), 1);
  EXPECT_EQ(PlannerSetting::dial(0.5, DrSupport::Reachable, "ns16", "a2").name(),
            "drcmpc-reach-e0.5-mns16-a2");
  // The planner configuration of a variant: the override on top of the study's.
  const PlannerConfig plain = c.plannerConfigOf(main_cell);
  const PlannerConfig varied =
      c.plannerConfigOf(PlannerSetting::dial(0.5, DrSupport::Reachable, "", "a2"));
  EXPECT_EQ(plain.v_ref, 12.0);
  EXPECT_EQ(varied.v_ref, 12.0);
  EXPECT_EQ(varied.alpha, 0.2);
  EXPECT_NE(plain.alpha, 0.2);
  EXPECT_EQ(varied.dr_support, DrSupport::Reachable);
  // Runs: the ns16 model's only in Scenario I; every key unique; the main cell's runs once.
  std::map<std::string, int> per_setting;
  for (const RunSpec& r : enumerateRuns(c)) {
    ++per_setting[r.setting.name()];
    if (r.setting.model == "ns16") {
      EXPECT_EQ(c.scenarios[r.scenario].label, "I") << r.key;
    }
  }
  EXPECT_EQ(per_setting["drcmpc-e0.1"], 2 * (3 * 2 + 1));
  EXPECT_EQ(per_setting["drcmpc-e0.5"], 2 * (3 * 1 + 1));
  EXPECT_EQ(per_setting["drcmpc-reach-e0-mns16-a2"], 3 * 1 + 1);
  // The configuration reads back as itself (the manifest's form).
  const StudyConfig back = studyConfigFromJson(toJson(c), "/nowhere");
  EXPECT_EQ(toJson(back), toJson(c));
  EXPECT_EQ(back.plannerConfigOf(PlannerSetting::dial(0, DrSupport::Samples, "", "a2")).alpha, 0.2);
  EXPECT_EQ(enumerateRuns(back).size(), enumerateRuns(c).size());
}

TEST(StudyManifest, IdentityIgnoresWhereTheModelCameFromButNotTheStudy) {
  StudyConfig c = loadStudyConfig(kStudies + "/smoke.json");
  StudyModels m;
  m.main = StudyModel{nullptr, "fixture-ns8", 0, "0123456789abcdef", 8};
  const json a = studyManifest(c, m);
  c.model.kind = ModelReference::Kind::File;
  c.model.path = "/somewhere/model.json";
  c.description = "another description";
  EXPECT_EQ(firstDifference(manifestIdentity(a), manifestIdentity(studyManifest(c, m))), "");
  c.runs = 3;
  EXPECT_EQ(firstDifference(manifestIdentity(a), manifestIdentity(studyManifest(c, m))),
            "study.runs");
  c.runs = 2;
  m.main->digest = "fedcba9876543210";
  EXPECT_EQ(firstDifference(manifestIdentity(a), manifestIdentity(studyManifest(c, m))),
            "model.digest");
  // The manifest alone describes the study.
  EXPECT_EQ(enumerateRuns(configFromManifest(a)).size(), enumerateRuns(c).size());

  // A dial model is known by its digest, not by where it was read from.
  c.dial.models = {DialModel{"trained", {}, 1, {}}};
  c.dial.models[0].model.kind = ModelReference::Kind::Store;
  c.dial.models[0].model.path = "/store/a";
  c.dial.models[0].model.name = "ns64";
  m.by_label["trained"] = StudyModel{nullptr, "ns64", 1, "00000000000000aa", 64};
  const json d = studyManifest(c, m);
  c.dial.models[0].model.path = "/store/b";
  EXPECT_EQ(firstDifference(manifestIdentity(d), manifestIdentity(studyManifest(c, m))), "");
  m.by_label["trained"].digest = "00000000000000bb";
  EXPECT_EQ(firstDifference(manifestIdentity(d), manifestIdentity(studyManifest(c, m))),
            "dial_models[0].digest");
}

// The dial's range as the responses report it: every number under the name, at any depth.
TEST(RunRow, ReportedValuesAreFoundWhereverTheResponseHasThem) {
  const json response = {
      {"status", "solved"},
      {"saturation_radius", 0.9},
      {"obstacles",
       {{{"id", "obstacle-1"},
         {"saturation_radius", {0.1, 0.2}},
         {"distance_to_distributions", 0.05}},
        {{"id", "obstacle-2"}, {"dr", {{"saturation_radius", {{0.3}, {0.4}}}}}}}}};
  std::vector<double> saturation = reportedValues(response, "saturation_radius");
  std::sort(saturation.begin(), saturation.end());
  EXPECT_EQ(saturation, (std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.9}));
  EXPECT_EQ(reportedValues(response, "distance_to_distributions"), (std::vector<double>{0.05}));
  EXPECT_TRUE(reportedValues(response, "radius_added").empty());
}

TEST(RunRow, JsonRoundTripKeepsEveryField) {
  RunSpec spec;
  spec.key = "scenario2.drcmpc-reach-e0.1.adversarial.r004";
  spec.setting = PlannerSetting::drcmpc(0.1, DrSupport::Reachable);
  RunRow r;
  r.key = spec.key;
  r.scenario_label = "II";
  r.scenario = "scenario2";
  r.setting = spec.setting;
  r.n_s = 8;
  r.behavior = "adversarial";
  r.run = 4;
  r.seed = 18446744073709551557ull;
  r.steps = 2;
  r.obstacle_ids = {"obstacle-1", "obstacle-2"};
  r.ego_initial = State(0, 0.5, 0, 10);
  r.obstacle_initial = {State(9.7, 0.5, 0, 1.3), State(20.2, 1.5, 0, 0.0)};
  r.min_distance = {0.69, 3.1};
  r.first_violation_t = {0.4, std::nullopt};
  r.min_distance_any = 0.69;
  r.violation = true;
  r.lane_change_t = 0.123;
  r.solve_ms_median = 40.5;
  r.solve_ms_p90 = 90.25;
  r.solve_ms_max = 1001.0;
  r.iterations_median = 61;
  r.statuses = {{"solved", 1}, {"fallback", 1}};
  r.deadline_steps = 1;
  r.saturation_radius_median = 0.42;
  r.distance_to_distributions_median = 0.07;
  r.solve_ms_steps = {40.5, 1001.0};
  r.iterations_steps = {61, 500};
  r.ego_path = {{0, 0.5}, {1, 0.5}, {2, 0.6}};
  r.obstacle_paths = {{{9.7, 0.5}, {9.8, 0.5}, {9.9, 0.5}},
                      {{20.2, 1.5}, {20.2, 1.5}, {20.2, 1.5}}};
  const json j = toJson(r, true);
  EXPECT_EQ(j["setting"], "drcmpc-reach-e0.1");
  EXPECT_EQ(j["planner"], "drcmpc");
  EXPECT_EQ(j["epsilon"], 0.1);
  const RunRow back = runRowFromJson(j, spec);
  EXPECT_EQ(toJson(back, true), j);
  EXPECT_TRUE(back.setting == spec.setting) << "the setting is the run spec's, support and all";
  EXPECT_FALSE(toJson(r, false).contains("detail"));
  json bad = j;
  bad["seed"] = "x";
  try {
    runRowFromJson(bad, spec);
    ADD_FAILURE() << "accepted a bad seed";
  } catch (const FieldError& e) {
    EXPECT_EQ(e.field(), "row.seed");
  }
  // Another run's row (the samples' run of the same epsilon) is not this run's.
  RunSpec samples = spec;
  samples.key = "scenario2.drcmpc-e0.1.adversarial.r004";
  samples.setting = PlannerSetting::drcmpc(0.1);
  try {
    runRowFromJson(j, samples);
    ADD_FAILURE() << "read the reachable run's row as the samples' run";
  } catch (const FieldError& e) {
    EXPECT_EQ(e.field(), "row.key");
  }
}

}  // namespace
}  // namespace drcmpc
