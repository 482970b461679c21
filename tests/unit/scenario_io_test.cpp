// Scenario files: the shipped ones load, round trip, and bad ones fail naming the field.
#include <gtest/gtest.h>

#include "io/scenario_json.h"

namespace drcmpc {
namespace {

using nlohmann::json;

std::string path(const std::string& name) {
  return std::string(DRCMPC_SOURCE_DIR) + "/config/scenarios/" + name;
}

std::string fieldOf(const json& j) {
  try {
    scenarioFromJson(j);
  } catch (const FieldError& e) {
    return e.field();
  }
  return "(accepted)";
}

TEST(ScenarioFiles, ShippedScenariosLoadAndRoundTrip) {
  for (const char* f : {"scenario1.json", "scenario2.json", "data_case1.json", "data_case2.json"}) {
    const Scenario s = loadScenarioFile(path(f));
    const Scenario back = scenarioFromJson(toJson(s));
    EXPECT_EQ(toJson(back), toJson(s)) << f;
  }
  const Scenario two = loadScenarioFile(path("scenario2.json"));
  ASSERT_EQ(two.obstacles.size(), 2u);
  EXPECT_EQ(two.obstacles[1].initial, State(20, 1.5, 0, 1));
  EXPECT_EQ(two.obstacles[1].v_max, 10.0);
  EXPECT_FALSE(loadScenarioFile(path("data_case1.json")).randomize.empty());
}

TEST(ScenarioFiles, BadFieldsAreNamed) {
  const json good = json::parse(R"({"format": "drcmpc-scenario/1", "name": "x",
      "ego": {"state": {"px": 0, "py": 0.5, "theta": 0, "v": 10}},
      "obstacles": [{"id": "a", "state": {"px": 10, "py": 0.5, "theta": 0, "v": 1}}]})");
  EXPECT_EQ(fieldOf(good), "(accepted)");
  auto with = [&](const std::string& pointer, const json& value) {
    json j = good;
    j[json::json_pointer(pointer)] = value;
    return fieldOf(j);
  };
  EXPECT_EQ(with("/format", "v0"), "format");
  EXPECT_EQ(with("/stepz", 3), "stepz");
  EXPECT_EQ(with("/steps", 0), "steps");
  EXPECT_EQ(with("/steps", 2.5), "steps");
  EXPECT_EQ(with("/d_safe_m2", -1), "d_safe_m2");
  EXPECT_EQ(with("/ego/state/v", "fast"), "ego.state.v");
  EXPECT_EQ(with("/ego/state/v", -1), "ego.state.v");
  EXPECT_EQ(with("/obstacles/0/behavior", "angry"), "obstacles[0].behavior");
  EXPECT_EQ(with("/obstacles/0/v_max_mps", 0), "obstacles[0].v_max_mps");
  EXPECT_EQ(with("/obstacles/0/state/v", 40), "obstacles[0].state.v");
  EXPECT_EQ(with("/obstacles/1", good["obstacles"][0]), "obstacles[1].id");
  EXPECT_EQ(with("/randomize", json::parse(R"({"ego": {"v_mps": {"uniform": [3, 1]}}})")),
            "randomize.ego.v_mps.uniform");
  EXPECT_EQ(with("/randomize", json::parse(R"({"ego": {"v_mps": {"normal": {"mean": 1}}}})")),
            "randomize.ego.v_mps.normal.std");
  EXPECT_EQ(with("/randomize", json::parse(R"({"obstacles": [{}, {}]})")), "randomize.obstacles");
  EXPECT_THROW(loadScenarioFile(path("missing.json")), FieldError);
}

TEST(ScenarioFiles, SamplingDrawsFromTheDistributions) {
  Scenario s = loadScenarioFile(path("data_case1.json"));
  std::mt19937_64 rng(5);
  int lane_changes = 0;
  for (int n = 0; n < 200; ++n) {
    const Scenario d = sampleScenario(s, rng);
    EXPECT_TRUE(d.randomize.empty());
    EXPECT_GE(d.ego.initial[kV], 6.0);
    EXPECT_LE(d.ego.initial[kV], 14.0);
    EXPECT_GE(d.obstacles[0].initial[kPx], 6.0);
    EXPECT_LE(d.obstacles[0].initial[kPx], 16.0);
    EXPECT_GE(d.obstacles[0].initial[kV], 0.0);
    if (!d.ego.lane_changes.empty()) {
      ++lane_changes;
      EXPECT_EQ(d.ego.lane_changes[0].y_ref, 1.5);
    }
  }
  EXPECT_GT(lane_changes, 60);
  EXPECT_LT(lane_changes, 140);
}

}  // namespace
}  // namespace drcmpc
