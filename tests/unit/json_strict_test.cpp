// Strict JSON input (io/json_read.h parseStrict, io/plan_json.cpp): a key given twice and an
// unknown field at any depth are refused, naming their path, in every reader that uses them.
#include <gtest/gtest.h>

#include <fstream>

#include "io/json_read.h"
#include "io/plan_json.h"
#include "io/planner_config_json.h"

using drcmpc::FieldError;
using nlohmann::json;
namespace jr = drcmpc::json_read;

namespace {

// The field a FieldError names, or "" when fn throws none.
template <class Fn>
std::string failingField(Fn fn) {
  try {
    fn();
  } catch (const FieldError& e) {
    return e.field();
  }
  return "";
}

const char* kPlan =
    R"({"planner": "nmpc", "ego": {"px": 0, "py": 0.5, "theta": 0, "v": 10},
        "obstacles": [{"id": "a", "px": 10, "py": 0.5, "theta": 0, "v": 1}]})";

}  // namespace

TEST(JsonStrict, DuplicateKeysAreRefusedWithTheirPath) {
  EXPECT_EQ(failingField([] { jr::parseStrict(R"({"planner": "drcmpc", "planner": "nmpc"})"); }),
            "planner");
  EXPECT_EQ(failingField([] { jr::parseStrict(R"({"ego": {"px": 0, "px": 1}})"); }), "ego.px");
  EXPECT_EQ(failingField([] {
              jr::parseStrict(R"({"obstacles": [{"id": "a"}, {"id": "b", "v": 1, "v": 2}]})");
            }),
            "obstacles[1].v");
  EXPECT_EQ(failingField([] { jr::parseStrict(R"([1, [2, 3], {"k": 1, "k": 2}])"); }), "[2].k");
  // The same key in different objects is fine; the value is the one nlohmann::json reads.
  const json j = jr::parseStrict(R"({"a": {"k": 1}, "b": {"k": 2}, "c": [{"k": 3}, {"k": 4}]})");
  EXPECT_EQ(j["c"][1]["k"], 4);
  EXPECT_THROW(jr::parseStrict("{\"a\": "), json::parse_error);
}

TEST(JsonStrict, PlanRequestRefusesUnknownNestedFields) {
  auto with = [](const std::function<void(json&)>& change) {
    json j = json::parse(kPlan);
    change(j);
    return failingField([&j] { drcmpc::planRequestFromJson(j); });
  };
  EXPECT_EQ(with([](json&) {}), "");
  EXPECT_EQ(with([](json& j) { j["obstacles"][0]["vx"] = 99; }), "obstacles[0].vx");
  EXPECT_EQ(with([](json& j) { j["ego"]["vx"] = 1; }), "ego.vx");
  EXPECT_EQ(with([](json& j) { j["u_prev"] = {{"a", 0}, {"delta", 0}, {"b", 1}}; }), "u_prev.b");
  EXPECT_EQ(with([](json& j) { j["goal"] = {{"px", 1}, {"py", 1}, {"pz", 1}}; }), "goal.pz");
  EXPECT_EQ(with([](json& j) { j["obstacles"][0].erase("id"); }), "obstacles[0].id");
}

TEST(JsonStrict, FilesWithDuplicateKeysAreRefused) {
  const std::string path = testing::TempDir() + "/dup-planner.json";
  std::ofstream(path) << R"({"horizon": 10, "horizon": 12})";
  EXPECT_EQ(failingField([&] { drcmpc::loadPlannerConfigFile(path); }), "horizon");
  EXPECT_EQ(failingField([&] { jr::parseFile(path); }), "horizon");
}
