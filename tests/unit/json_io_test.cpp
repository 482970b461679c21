// The JSON edges: model files (round trip bit for bit, atomic save, errors naming the field),
// plan requests and responses, and the planner configuration.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include "core/planner/request_validation.h"
#include "io/model_json.h"
#include "io/plan_json.h"
#include "io/planner_config_json.h"
#include "test_fixtures.h"

namespace drcmpc::test {
namespace {

using nlohmann::json;

// The field of the FieldError that f throws ("<none>" when it throws nothing, "<other>" when
// it throws something else).
template <class F>
std::string fieldOf(F&& f) {
  try {
    f();
  } catch (const FieldError& e) {
    return e.field();
  } catch (...) {
    return "<other>";
  }
  return "<none>";
}

// A fresh temporary directory, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "drcmpc-json-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

void expectSameModel(const CkmeModel& a, const CkmeModel& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.horizon, b.horizon);
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_EQ(a.lambda, b.lambda);
  EXPECT_EQ(a.frame, b.frame);
  EXPECT_EQ(a.output, b.output);
  EXPECT_EQ(a.context, b.context);
  EXPECT_EQ(json::parse(a.metadata_json), json::parse(b.metadata_json));
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (size_t s = 0; s < a.steps.size(); ++s) {
    SCOPED_TRACE("step " + std::to_string(s));
    const CkmeStepData &x = a.steps[s], &y = b.steps[s];
    EXPECT_EQ(x.i, y.i);
    ASSERT_EQ(x.Z.rows(), y.Z.rows());
    ASSERT_EQ(x.Z.cols(), y.Z.cols());
    ASSERT_EQ(x.P.rows(), y.P.rows());
    ASSERT_EQ(x.P.cols(), y.P.cols());
    // Bit for bit: exact equality of every double.
    EXPECT_TRUE((x.Z.array() == y.Z.array()).all());
    EXPECT_TRUE((x.P.array() == y.P.array()).all());
    EXPECT_EQ(x.input_length_scale, y.input_length_scale);
    EXPECT_EQ(x.output_length_scale, y.output_length_scale);
    EXPECT_EQ(x.epsilon, y.epsilon);
  }
}

TEST(ModelJson, RoundTripIsBitForBit) {
  for (CkmeOutput out : {CkmeOutput::ResidualCv, CkmeOutput::Position}) {
    FixtureOptions o;
    o.output = out;
    o.frame = out == CkmeOutput::Position ? CkmeFrame::Absolute : CkmeFrame::EgoRelativeX;
    CkmeModel m = makeFixtureModel(o);
    m.steps[3].epsilon.reset();  // an absent epsilon must stay absent
    // Through the JSON value and through its text.
    expectSameModel(m, modelFromJson(toJson(m)));
    expectSameModel(m, modelFromJson(json::parse(toJson(m).dump())));
    const json j = toJson(m);
    EXPECT_EQ(j["format"], "drcmpc-ckme/1");
    EXPECT_TRUE(j["steps"][3]["epsilon"].is_null());
    EXPECT_EQ(j["output"], toString(out));
  }
}

TEST(ModelJson, SaveAndLoadThroughAFile) {
  TempDir dir;
  const CkmeModel m = makeFixtureModel(FixtureOptions{});
  const std::string path = dir.file("model.json");
  saveModelFile(m, path);
  expectSameModel(m, loadModelFile(path));
  // Overwriting keeps a whole file and leaves no temporary behind.
  CkmeModel m2 = m;
  m2.version = 2;
  saveModelFile(m2, path);
  EXPECT_EQ(loadModelFile(path).version, 2);
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.file(""))) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

json fixtureModelJson() { return toJson(makeFixtureModel(FixtureOptions{})); }

TEST(ModelJson, BadFormatTag) {
  json j = fixtureModelJson();
  j["format"] = "drcmpc-ckme/2";
  EXPECT_EQ(fieldOf([&] { modelFromJson(j); }), "format");
  j.erase("format");
  EXPECT_EQ(fieldOf([&] { modelFromJson(j); }), "format");
}

TEST(ModelJson, MissingStepMatrix) {
  json j = fixtureModelJson();
  j["steps"][2].erase("Z");
  EXPECT_EQ(fieldOf([&] { modelFromJson(j); }), "steps[2].Z");
  j = fixtureModelJson();
  j["steps"][5].erase("P");
  EXPECT_EQ(fieldOf([&] { modelFromJson(j); }), "steps[5].P");
}

TEST(ModelJson, StringInANumberNamesTheField) {
  json j = fixtureModelJson();
  j["steps"][1]["input_length_scale"] = "0.5";
  EXPECT_EQ(fieldOf([&] { modelFromJson(j); }), "steps[1].input_length_scale");
  j = fixtureModelJson();
  j["steps"][0]["Z"][2][1] = "abc";
  EXPECT_EQ(fieldOf([&] { modelFromJson(j); }), "steps[0].Z");
  j = fixtureModelJson();
  j["lambda"] = "1e-4";
  EXPECT_EQ(fieldOf([&] { modelFromJson(j); }), "lambda");
  j = fixtureModelJson();
  j["steps"][4]["epsilon"] = "0.1";
  EXPECT_EQ(fieldOf([&] { modelFromJson(j); }), "steps[4].epsilon");
}

TEST(ModelJson, WrongStepCount) {
  json j = fixtureModelJson();
  j["steps"].erase(j["steps"].size() - 1);  // 7 steps for horizon 8
  EXPECT_EQ(fieldOf([&] { modelFromJson(j); }), "steps");
  j = fixtureModelJson();
  j["horizon"] = 9;
  EXPECT_EQ(fieldOf([&] { modelFromJson(j); }), "steps");
}

TEST(ModelJson, ValidationErrorsKeepTheirField) {
  json j = fixtureModelJson();
  j["steps"][6]["output_length_scale"] = -1.0;
  EXPECT_EQ(fieldOf([&] { modelFromJson(j); }), "steps[6].output_length_scale");
  j = fixtureModelJson();
  j["steps"][0]["Z"][0].push_back(0.0);  // row 0 one entry longer than the others
  EXPECT_EQ(fieldOf([&] { modelFromJson(j); }), "steps[0].Z");
  j = fixtureModelJson();
  for (auto& row : j["steps"][0]["Z"]) row.push_back(0.0);  // width 5, expected 4
  EXPECT_EQ(fieldOf([&] { modelFromJson(j); }), "steps[0].Z");
  j = fixtureModelJson();
  j["frame"] = "relative";
  EXPECT_EQ(fieldOf([&] { modelFromJson(j); }), "frame");
}

TEST(ModelJson, FileErrorsThrowFieldError) {
  TempDir dir;
  EXPECT_THROW(loadModelFile(dir.file("missing.json")), FieldError);
  const std::string bad = dir.file("bad.json");
  std::ofstream(bad) << "{\"format\": \"drcmpc-ckme/1\", \"steps\": [";
  EXPECT_THROW(loadModelFile(bad), FieldError);
  EXPECT_EQ(fieldOf([&] { loadModelFile(bad); }), "model");
}

// ---- plan requests ----

json fullRequest() {
  return json::parse(R"({
    "request_id": "r-42", "planner": "drcmpc", "client_id": "car-7", "model": "fixture",
    "ego": {"px": 1.5, "py": 0.5, "theta": 0.01, "v": 9.5},
    "u_prev": {"a": 0.25, "delta": -0.02},
    "obstacles": [{"id": "lead", "px": 10, "py": 0.5, "theta": 0, "v": 1},
                  {"id": 7, "px": 20, "py": 1.5, "theta": 0.1, "v": 2.5}],
    "v_ref": 12, "epsilon": 0.2, "alpha": 0.05, "d_safe": 0.8
  })");
}

TEST(PlanRequestJson, FullRequestParsesEveryField) {
  const PlanRequest r = planRequestFromJson(fullRequest());
  EXPECT_EQ(r.request_id, "r-42");
  EXPECT_EQ(r.planner, "drcmpc");
  EXPECT_EQ(r.ego, State(1.5, 0.5, 0.01, 9.5));
  EXPECT_EQ(r.u_prev, Control(0.25, -0.02));
  ASSERT_EQ(r.obstacles.size(), 2u);
  EXPECT_EQ(r.obstacles[0].id, "lead");
  EXPECT_EQ(r.obstacles[0].state, State(10, 0.5, 0, 1));
  EXPECT_EQ(r.obstacles[1].id, "7");  // integer ids become strings
  EXPECT_EQ(r.obstacles[1].state, State(20, 1.5, 0.1, 2.5));
  EXPECT_EQ(r.v_ref, 12.0);
  EXPECT_EQ(r.epsilon, 0.2);
  EXPECT_FALSE(r.epsilon_from_model);
  EXPECT_EQ(r.alpha, 0.05);
  EXPECT_EQ(r.d_safe, 0.8);
  // And back: toJson(request) parses to the same request.
  const PlanRequest again = planRequestFromJson(toJson(r));
  EXPECT_EQ(again.ego, r.ego);
  EXPECT_EQ(again.obstacles[1].id, "7");
  EXPECT_EQ(again.epsilon, r.epsilon);
}

TEST(PlanRequestJson, MinimalRequestKeepsDefaults) {
  const PlanRequest r =
      planRequestFromJson(json::parse(R"({"ego": {"px": 0, "py": 0.5, "theta": 0, "v": 10}})"));
  EXPECT_EQ(r.planner, "nmpc");
  EXPECT_EQ(r.u_prev, Control::Zero());
  EXPECT_TRUE(r.obstacles.empty());
  EXPECT_FALSE(r.v_ref || r.epsilon || r.alpha || r.d_safe);
  EXPECT_FALSE(r.epsilon_from_model);
}

TEST(PlanRequestJson, EpsilonModel) {
  json j = fullRequest();
  j["epsilon"] = "model";
  const PlanRequest r = planRequestFromJson(j);
  EXPECT_TRUE(r.epsilon_from_model);
  EXPECT_FALSE(r.epsilon.has_value());
  EXPECT_EQ(toJson(r)["epsilon"], "model");
}

TEST(PlanRequestJson, MissingEgo) {
  json j = fullRequest();
  j.erase("ego");
  EXPECT_EQ(fieldOf([&] { planRequestFromJson(j); }), "ego");
}
TEST(PlanRequestJson, EgoPxString) {
  json j = fullRequest();
  j["ego"]["px"] = "1.5";
  EXPECT_EQ(fieldOf([&] { planRequestFromJson(j); }), "ego.px");
}
TEST(PlanRequestJson, ObstaclesNotAnArray) {
  json j = fullRequest();
  j["obstacles"] = json::object();
  EXPECT_EQ(fieldOf([&] { planRequestFromJson(j); }), "obstacles");
}
TEST(PlanRequestJson, ObstacleSpeedMissing) {
  json j = fullRequest();
  j["obstacles"][1].erase("v");
  EXPECT_EQ(fieldOf([&] { planRequestFromJson(j); }), "obstacles[1].v");
}
TEST(PlanRequestJson, UnknownTopLevelField) {
  json j = fullRequest();
  j["foo"] = 1;
  EXPECT_EQ(fieldOf([&] { planRequestFromJson(j); }), "foo");
}
TEST(PlanRequestJson, EpsilonBadString) {
  json j = fullRequest();
  j["epsilon"] = "abc";
  EXPECT_EQ(fieldOf([&] { planRequestFromJson(j); }), "epsilon");
}
TEST(PlanRequestJson, OtherTypeErrorsNameTheirField) {
  json j = fullRequest();
  j["u_prev"]["delta"] = true;
  EXPECT_EQ(fieldOf([&] { planRequestFromJson(j); }), "u_prev.delta");
  j = fullRequest();
  j["alpha"] = "0.1";
  EXPECT_EQ(fieldOf([&] { planRequestFromJson(j); }), "alpha");
  j = fullRequest();
  j["obstacles"][0]["id"] = 1.5;
  EXPECT_EQ(fieldOf([&] { planRequestFromJson(j); }), "obstacles[0].id");
  EXPECT_EQ(fieldOf([&] { planRequestFromJson(json::array()); }), "request");
}

TEST(PlanRequestJson, ReportSupportIsAStrictBoolAndClassAShortString) {
  json j = fullRequest();
  EXPECT_FALSE(planRequestFromJson(j).report_support);  // off unless asked
  EXPECT_TRUE(planRequestFromJson(j).obstacles[0].obstacle_class.empty());
  EXPECT_FALSE(toJson(planRequestFromJson(j)).contains("report_support"));
  j["report_support"] = true;
  j["obstacles"][0]["class"] = "pedestrian";
  const PlanRequest r = planRequestFromJson(j);
  EXPECT_TRUE(r.report_support);
  EXPECT_EQ(r.obstacles[0].obstacle_class, "pedestrian");
  EXPECT_TRUE(r.obstacles[1].obstacle_class.empty());
  // And back.
  const json back = toJson(r);
  EXPECT_EQ(back["report_support"], true);
  EXPECT_EQ(back["obstacles"][0]["class"], "pedestrian");
  EXPECT_FALSE(back["obstacles"][1].contains("class"));
  const PlanRequest again = planRequestFromJson(back);
  EXPECT_TRUE(again.report_support);
  EXPECT_EQ(again.obstacles[0].obstacle_class, "pedestrian");
  // Strict: no 1, no "true", no null for a bool; a class is a string of at most the id limit.
  for (const json& bad : {json(1), json("true"), json(nullptr)}) {
    json k = fullRequest();
    k["report_support"] = bad;
    EXPECT_EQ(fieldOf([&] { planRequestFromJson(k); }), "report_support") << bad.dump();
  }
  json k = fullRequest();
  k["obstacles"][1]["class"] = 3;
  EXPECT_EQ(fieldOf([&] { planRequestFromJson(k); }), "obstacles[1].class");
  k["obstacles"][1]["class"] = std::string(RequestLimits::kMaxObstacleIdLength + 1, 'c');
  EXPECT_EQ(fieldOf([&] { planRequestFromJson(k); }), "obstacles[1].class");
  k["obstacles"][1]["class"] = std::string(RequestLimits::kMaxObstacleIdLength, 'c');
  EXPECT_EQ(planRequestFromJson(k).obstacles[1].obstacle_class.size(),
            RequestLimits::kMaxObstacleIdLength);
  k["obstacles"][1]["klass"] = "vehicle";  // a typo is still refused
  EXPECT_EQ(fieldOf([&] { planRequestFromJson(k); }), "obstacles[1].klass");
}

// ---- plan responses ----

TEST(PlanResponseJson, KeysAndNullForMinusInfinity) {
  PlanResponse r;
  r.request_id = "r-1";
  r.status = PlanStatus::Solved;
  r.message = "converged";
  r.planner = "drcmpc";
  r.model_name = "fixture";
  r.model_version = 3;
  r.controls = {Control(1.0, 0.1)};
  r.states = {State(0, 0.5, 0, 10), State(1, 0.5, 0, 10.1)};
  r.obstacles = {{"lead", "ckme", {Eigen::Vector2d(10.1, 0.5)}, {}}};
  r.risk = {{-1.5, -std::numeric_limits<double>::infinity()}};
  r.epsilon = {0.1, 0.1};
  r.iterations = 12;
  r.solve_ms = 3.5;
  r.cost = 0.25;
  r.attempts = {{"cold", "ok", 12, 3.0}};
  const json j = toJson(r);
  for (const char* key :
       {"request_id", "status", "message", "planner", "model", "controls", "states", "obstacles",
        "risk", "iterations", "solve_ms", "cost", "attempts"})
    EXPECT_TRUE(j.contains(key)) << key;
  ASSERT_EQ(j["attempts"].size(), 1u);
  EXPECT_EQ(j["attempts"][0], json({{"kind", "cold"},
                                    {"status", "ok"},
                                    {"iterations", 12},
                                    {"ms", 3.0},
                                    {"evaluation_errors", 0}}));
  // Through the wire format: the -inf bound is null, the finite one a number.
  const json w = json::parse(j.dump());
  EXPECT_EQ(w["status"], "solved");
  EXPECT_EQ(w["model"]["name"], "fixture");
  EXPECT_EQ(w["model"]["version"], 3);
  EXPECT_EQ(w["states"][1][3], 10.1);
  EXPECT_EQ(w["controls"][0][1], 0.1);
  EXPECT_EQ(w["obstacles"][0]["predicted"][0][0], 10.1);
  ASSERT_EQ(w["risk"].size(), 1u);
  ASSERT_EQ(w["risk"][0].size(), 2u);
  EXPECT_EQ(w["risk"][0][0], -1.5);
  EXPECT_TRUE(w["risk"][0][1].is_null());
  EXPECT_EQ(w["iterations"], 12);
  EXPECT_FALSE(w.contains("field"));           // only invalid responses carry it
  EXPECT_TRUE(w["fallback_cause"].is_null());  // only fallbacks have a cause
}

TEST(PlanResponseJson, AFallbackCauseReadsBackAndAnUnknownOneNamesTheField) {
  PlanResponse r;
  r.request_id = "f-1";
  r.status = PlanStatus::Fallback;
  for (FallbackCause c :
       {FallbackCause::NotConverged, FallbackCause::CheckRejected, FallbackCause::InternalError,
        FallbackCause::WorkerLost, FallbackCause::Deadline}) {
    r.fallback_cause = c;
    const json w = json::parse(toJson(r).dump());
    EXPECT_EQ(w["fallback_cause"], toString(c));
    EXPECT_EQ(planResponseFromJson(w).fallback_cause, c);
  }
  json bad = toJson(r);
  for (const json& value : {json("tired"), json(""), json(3)}) {
    bad["fallback_cause"] = value;
    try {
      planResponseFromJson(bad);
      ADD_FAILURE() << value.dump() << " was accepted";
    } catch (const FieldError& e) {
      EXPECT_EQ(e.field(), "fallback_cause");
    }
  }
}

TEST(PlanResponseJson, NmpcHasNullModelAndInvalidHasField) {
  PlanResponse r;
  r.status = PlanStatus::Invalid;
  r.planner = "nmpc";
  r.field = "ego.px";
  r.message = "ego.px: must be a finite number";
  const json w = json::parse(toJson(r).dump());
  EXPECT_TRUE(w["model"].is_null());
  EXPECT_EQ(w["status"], "invalid");
  EXPECT_EQ(w["field"], "ego.px");
}

TEST(PlanResponseJson, ReadsBackWhatToJsonWritesThroughText) {
  PlanResponse r;
  r.request_id = "scenario1-3";
  r.status = PlanStatus::SolvedSoft;
  r.message = "softened";
  r.planner = "drcmpc";
  r.model_name = "fixture";
  r.model_version = 2;
  r.controls = {Control(1.0 / 3.0, -0.1), Control(0.7, 0.0)};
  r.states = {State(0, 0.5, 0, 10), State(1.0 / 7.0, 0.5, 1e-9, 10.1)};
  r.obstacles = {{"lead", "ckme", {Eigen::Vector2d(10.1, 0.5), Eigen::Vector2d(10.2, 0.5)}, {}}};
  r.risk = {{-1.5, -std::numeric_limits<double>::infinity()}};
  r.epsilon = {0.1, 0.2};
  r.epsilon_effective = {{0.15, 0.25}};
  r.iterations = 12;
  r.solve_ms = 3.5;
  r.cost = 0.25;
  r.max_slack = 1e-3;
  r.solver_status = "solved";
  r.warm_started = true;
  r.attempts = {{"cold", "max_iterations", 7, 2.25}, {"soft", "ok", 5, 1.0 / 3.0}};
  const PlanResponse b = planResponseFromJson(json::parse(toJson(r).dump()));
  EXPECT_EQ(b.request_id, r.request_id);
  EXPECT_EQ(b.status, r.status);
  EXPECT_EQ(b.message, r.message);
  EXPECT_EQ(b.planner, r.planner);
  EXPECT_EQ(b.model_name, r.model_name);
  EXPECT_EQ(b.model_version, r.model_version);
  ASSERT_EQ(b.controls.size(), 2u);
  ASSERT_EQ(b.states.size(), 2u);
  // Bit for bit: nlohmann writes the shortest text that reads back as the same double.
  EXPECT_EQ(b.controls[0], r.controls[0]);
  EXPECT_EQ(b.states[1], r.states[1]);
  ASSERT_EQ(b.obstacles.size(), 1u);
  EXPECT_EQ(b.obstacles[0].id, "lead");
  EXPECT_EQ(b.obstacles[0].predictor, "ckme");
  EXPECT_EQ(b.obstacles[0].predicted, r.obstacles[0].predicted);
  EXPECT_EQ(b.risk, r.risk);  // null reads back as -inf
  EXPECT_EQ(b.epsilon, r.epsilon);
  EXPECT_EQ(b.epsilon_effective, r.epsilon_effective);
  EXPECT_EQ(b.iterations, 12);
  EXPECT_EQ(b.solve_ms, 3.5);
  EXPECT_EQ(b.cost, 0.25);
  EXPECT_EQ(b.max_slack, 1e-3);
  EXPECT_EQ(b.solver_status, "solved");
  EXPECT_TRUE(b.warm_started);
  ASSERT_EQ(b.attempts.size(), 2u);
  EXPECT_EQ(b.attempts[0].kind, "cold");
  EXPECT_EQ(b.attempts[0].status, "max_iterations");
  EXPECT_EQ(b.attempts[0].iterations, 7);
  EXPECT_EQ(b.attempts[0].ms, 2.25);
  EXPECT_EQ(b.attempts[1].kind, "soft");
  EXPECT_EQ(b.attempts[1].ms, 1.0 / 3.0);
  // Written again, the same JSON.
  EXPECT_EQ(toJson(b).dump(), toJson(r).dump());
}

// The dial's range, the ball's centre and kernel, the per-step support and the attempts'
// evaluation errors: written when present and read back bit for bit.
PlanResponse responseWithSupport() {
  PlanResponse r;
  r.request_id = "support-1";
  r.status = PlanStatus::Solved;
  r.planner = "drcmpc";
  r.states = {State(0, 0.5, 0, 10), State(1, 0.5, 0, 10), State(2, 0.5, 0, 10)};
  r.controls = {Control(0, 0), Control(0, 0)};
  ObstaclePrediction o{
      "lead", "ckme", {Eigen::Vector2d(10.1, 0.5), Eigen::Vector2d(10.2, 0.5)}, {}};
  StepSupport samples_only;
  samples_only.samples = {Eigen::Vector2d(10.0, 0.4), Eigen::Vector2d(10.3, 0.6)};
  samples_only.weights = {0.25, 0.75};
  StepSupport reachable;
  reachable.samples = {Eigen::Vector2d(10.1, 0.45)};
  reachable.weights = {1.0 / 3.0, 2.0 / 3.0};
  reachable.has_box = true;
  reachable.box_lo = Eigen::Vector2d(9.0, -0.5);
  reachable.box_hi = Eigen::Vector2d(11.5, 1.75);
  reachable.cells = {Eigen::Vector2d(9.5, 0.0)};
  o.support = {samples_only, reachable};
  r.obstacles = {o};
  r.risk = {{-1.0, -0.5}};
  r.saturation_radius = {{0.75, std::numeric_limits<double>::quiet_NaN()}};
  r.distance_to_distributions = {{0.125, 1.0 / 7.0}};
  r.dr_centre = "embedding";
  r.dr_kernel_length = 1.5;
  r.attempts = {{"cold", "ok", 9, 2.5, 4}};
  return r;
}

TEST(PlanResponseJson, SupportDialAndEvaluationErrorsReadBack) {
  const PlanResponse r = responseWithSupport();
  const json j = toJson(r);
  const json& steps = j["obstacles"][0]["support"];
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0]["samples"], json::parse("[[10.0, 0.4], [10.3, 0.6]]"));
  EXPECT_EQ(steps[0]["weights"], json::parse("[0.25, 0.75]"));
  EXPECT_FALSE(steps[0].contains("box"));  // the samples' support has no box
  EXPECT_EQ(steps[0]["cells"], json::array());
  EXPECT_EQ(steps[1]["box"], json::parse("[[9.0, -0.5], [11.5, 1.75]]"));
  EXPECT_EQ(j["saturation_radius"][0].dump(), "[0.75,null]");  // NaN is written as null
  EXPECT_EQ(j["dr_centre"], "embedding");
  EXPECT_EQ(j["dr_kernel_length"], 1.5);
  EXPECT_EQ(j["attempts"][0]["evaluation_errors"], 4);

  const PlanResponse b = planResponseFromJson(json::parse(j.dump()));
  ASSERT_EQ(b.obstacles.size(), 1u);
  ASSERT_EQ(b.obstacles[0].support.size(), 2u);
  const StepSupport &s0 = b.obstacles[0].support[0], &s1 = b.obstacles[0].support[1];
  EXPECT_EQ(s0.samples, r.obstacles[0].support[0].samples);
  EXPECT_EQ(s0.weights, r.obstacles[0].support[0].weights);
  EXPECT_FALSE(s0.has_box);
  EXPECT_TRUE(s0.cells.empty());
  EXPECT_EQ(s1.weights, r.obstacles[0].support[1].weights);
  EXPECT_TRUE(s1.has_box);
  EXPECT_EQ(s1.box_lo, Eigen::Vector2d(9.0, -0.5));
  EXPECT_EQ(s1.box_hi, Eigen::Vector2d(11.5, 1.75));
  EXPECT_EQ(s1.cells, r.obstacles[0].support[1].cells);
  ASSERT_EQ(b.saturation_radius.size(), 1u);
  EXPECT_EQ(b.saturation_radius[0][0], 0.75);
  EXPECT_TRUE(std::isnan(b.saturation_radius[0][1]));
  EXPECT_EQ(b.distance_to_distributions, r.distance_to_distributions);
  EXPECT_EQ(b.dr_centre, "embedding");
  EXPECT_EQ(b.dr_kernel_length, 1.5);
  ASSERT_EQ(b.attempts.size(), 1u);
  EXPECT_EQ(b.attempts[0].evaluation_errors, 4);
  EXPECT_EQ(toJson(b).dump(), j.dump());

  // Without them (NMPC, or report_support off) none of the keys is written.
  PlanResponse plain = r;
  plain.obstacles[0].support.clear();
  plain.saturation_radius.clear();
  plain.distance_to_distributions.clear();
  plain.dr_centre.clear();
  const json p = toJson(plain);
  for (const char* key :
       {"saturation_radius", "distance_to_distributions", "dr_centre", "dr_kernel_length"})
    EXPECT_FALSE(p.contains(key)) << key;
  EXPECT_FALSE(p["obstacles"][0].contains("support"));
}

TEST(PlanResponseJson, ABadSupportNamesItsField) {
  const json good = toJson(responseWithSupport());
  auto fieldOfBad = [&](const std::function<void(json&)>& spoil) {
    json j = good;
    spoil(j);
    return fieldOf([&] { planResponseFromJson(j); });
  };
  EXPECT_EQ(fieldOfBad([](json& j) { j["obstacles"][0]["support"] = 1; }), "obstacles[0].support");
  EXPECT_EQ(
      fieldOfBad([](json& j) { j["obstacles"][0]["support"][1]["samples"][0] = json::array({1}); }),
      "obstacles[0].support[1].samples[0]");
  EXPECT_EQ(
      fieldOfBad([](json& j) { j["obstacles"][0]["support"][0]["weights"] = json::array({"a"}); }),
      "obstacles[0].support[0].weights[0]");
  EXPECT_EQ(fieldOfBad([](json& j) {
              j["obstacles"][0]["support"][1]["box"] = {{1, 2}};
            }),
            "obstacles[0].support[1].box");
  EXPECT_EQ(fieldOfBad([](json& j) { j["saturation_radius"] = 0.5; }), "saturation_radius");
  EXPECT_EQ(fieldOfBad([](json& j) { j["dr_kernel_length"] = "1.5"; }), "dr_kernel_length");
  EXPECT_EQ(fieldOfBad([](json& j) { j["attempts"][0]["evaluation_errors"] = -1; }),
            "attempts[0].evaluation_errors");
}

TEST(PlanResponseJson, ReaderNamesTheBadField) {
  PlanResponse r;
  r.request_id = "x";
  r.status = PlanStatus::Solved;
  r.states = {State(0, 0.5, 0, 10)};
  const json good = toJson(r);
  auto fieldOfBad = [&](const std::function<void(json&)>& spoil) {
    json j = good;
    spoil(j);
    try {
      planResponseFromJson(j);
    } catch (const FieldError& e) {
      return e.field();
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(fieldOfBad([](json& j) { j["status"] = "busy"; }), "status");
  EXPECT_EQ(fieldOfBad([](json& j) { j.erase("request_id"); }), "request_id");
  EXPECT_EQ(fieldOfBad([](json& j) { j["states"][0] = json::array({1, 2}); }), "states[0]");
  EXPECT_EQ(fieldOfBad([](json& j) {
              j["controls"] = json::array({json::array({"a", 0})});
            }),
            "controls[0][0]");
  EXPECT_EQ(fieldOfBad([](json& j) { j["model"] = {{"name", "m"}}; }), "model.version");
  EXPECT_EQ(fieldOfBad([](json& j) { j["warm_started"] = 1; }), "warm_started");
  EXPECT_EQ(fieldOfBad([](json& j) { j["attempts"] = 1; }), "attempts");
  EXPECT_EQ(fieldOfBad([](json& j) {
              j["attempts"] = json::array({{{"kind", "cold"}, {"status", "ok"}}});
            }),
            "attempts[0].iterations");
  EXPECT_EQ(fieldOfBad([](json& j) {
              j["attempts"] = json::array({{{"status", "ok"}, {"iterations", 1}}});
            }),
            "attempts[0].kind");
  EXPECT_EQ(fieldOfBad([](json& j) { j["newer_field"] = 1; }), "(no error)");
}

// ---- planner configuration ----

TEST(PlannerConfigJson, EmptyObjectGivesDefaults) {
  const PlannerConfig c = plannerConfigFromJson(json::object());
  const PlannerConfig d;
  EXPECT_EQ(c.horizon, d.horizon);
  EXPECT_EQ(c.model.wheelbase, d.model.wheelbase);
  EXPECT_EQ(c.model.dt, d.model.dt);
  EXPECT_EQ(c.v_ref, d.v_ref);
  EXPECT_EQ(c.y_ref, d.y_ref);
  EXPECT_EQ(c.d_safe, d.d_safe);
  EXPECT_EQ(c.alpha, d.alpha);
  EXPECT_EQ(c.epsilon, d.epsilon);
  EXPECT_EQ(c.max_obstacles, d.max_obstacles);
  EXPECT_EQ(c.soft_penalty, d.soft_penalty);
  EXPECT_EQ(c.weights.R1, d.weights.R1);
  EXPECT_EQ(c.weights.R2, d.weights.R2);
  EXPECT_EQ(c.weights.Q_stage, d.weights.Q_stage);
  EXPECT_EQ(c.weights.Q_terminal, d.weights.Q_terminal);
  EXPECT_EQ(c.solver.mu_strategy, d.solver.mu_strategy);
  EXPECT_EQ(c.solver.max_iterations, d.solver.max_iterations);
  EXPECT_EQ(c.features.max_rank, d.features.max_rank);
  EXPECT_EQ(c.dr_certificate_regularization, d.dr_certificate_regularization);
  EXPECT_EQ(c.dr_mu_strategy, d.dr_mu_strategy);
  EXPECT_EQ(c.dr_max_iterations, d.dr_max_iterations);
}

TEST(PlannerConfigJson, DrSolverFieldsAreRead) {
  const PlannerConfig c = plannerConfigFromJson(json::parse(R"({
    "dr_certificate_regularization": 0, "dr_mu_strategy": "monotone", "dr_max_iterations": 77
  })"));
  EXPECT_EQ(c.dr_certificate_regularization, 0.0);
  EXPECT_EQ(c.dr_mu_strategy, "monotone");
  EXPECT_EQ(c.dr_max_iterations, 77);
  EXPECT_EQ(fieldOf([] { plannerConfigFromJson(json::parse(R"({"dr_mu_strategy": "fast"})")); }),
            "dr_mu_strategy");
  EXPECT_EQ(fieldOf([] { plannerConfigFromJson(json::parse(R"({"dr_max_iterations": 0})")); }),
            "dr_max_iterations");
  EXPECT_EQ(fieldOf([] {
              plannerConfigFromJson(json::parse(R"({"dr_certificate_regularization": -1})"));
            }),
            "dr_certificate_regularization");
}

TEST(PlannerConfigJson, ReachableSupportFieldsAreRead) {
  const PlannerConfig c = plannerConfigFromJson(json::parse(R"({
    "dr_support": "reachable",
    "dr_support_grid": {"spacing": 0.3, "window": 0.6, "cell_losses": false, "margin": true},
    "obstacle_limits": {"vehicle": {"a_min": -3, "a_max": 2, "y_max": 3.5}}
  })"));
  EXPECT_EQ(c.dr_support, DrSupport::Reachable);
  EXPECT_EQ(c.dr_support_grid.spacing, 0.3);
  EXPECT_EQ(c.dr_support_grid.window, 0.6);
  EXPECT_FALSE(c.dr_support_grid.cell_losses);
  EXPECT_TRUE(c.dr_support_grid.margin);
  EXPECT_EQ(c.obstacle_classes.at("vehicle").a_min, -3.0);
  EXPECT_EQ(c.obstacle_classes.at("vehicle").a_max, 2.0);
  EXPECT_EQ(c.obstacle_classes.at("vehicle").y_max, 3.5);
  EXPECT_EQ(c.obstacle_classes.at("vehicle").v_max, ObstacleLimits{}.v_max);
  const PlannerConfig defaults = plannerConfigFromJson(json::object());
  EXPECT_EQ(defaults.dr_support, DrSupport::Reachable);
  EXPECT_EQ(defaults.dr_centre, DrCentre::Distribution);
  EXPECT_EQ(defaults.default_obstacle_class, "car");
  EXPECT_EQ(defaults.obstacle_classes.at("car").a_max, 4.0);
  for (const auto& [text, field] : std::vector<std::pair<const char*, const char*>>{
           {R"({"dr_support": "grid"})", "dr_support"},
           {R"({"dr_support_grid": {"spacing": 0}})", "dr_support_grid.spacing"},
           {R"({"dr_support_grid": {"margin": 1}})", "dr_support_grid.margin"},
           {R"({"dr_support_grid": {"step": 1}})", "dr_support_grid.step"},
           {R"({"obstacle_limits": {"truck": 1}})", "obstacle_limits.truck"},
           {R"({"obstacle_limits": {"truck": {"jerk": 1}}})", "obstacle_limits.truck.jerk"},
           {R"({"default_obstacle_class": "bus"})", "default_obstacle_class"},
           {R"({"dr_centre": "middle"})", "dr_centre"},
           {R"({"obstacle_limits": {"vehicle": {"a_max": -1}}})", "obstacle_limits.vehicle.a_max"},
           {R"({"obstacle_limits": {"vehicle": {"y_min": 3, "y_max": 1}}})",
            "obstacle_limits.vehicle.y_max"}})
    EXPECT_EQ(fieldOf([&] { plannerConfigFromJson(json::parse(text)); }), field) << text;
}

TEST(PlannerConfigJson, ValuesAreRead) {
  const PlannerConfig c = plannerConfigFromJson(json::parse(R"({
    "horizon": 6, "d_safe": 0.75, "weights": {"R2": [0.5, 0.25]},
    "solver": {"mu_strategy": "monotone", "max_iterations": 50, "warm_start": false}
  })"));
  EXPECT_EQ(c.horizon, 6);
  EXPECT_EQ(c.d_safe, 0.75);
  EXPECT_EQ(c.weights.R2, Eigen::Vector2d(0.5, 0.25));
  EXPECT_EQ(c.solver.mu_strategy, "monotone");
  EXPECT_EQ(c.solver.max_iterations, 50);
  EXPECT_FALSE(c.solver.warm_start);
}

TEST(PlannerConfigJson, UnknownKeysAreRejectedByName) {
  EXPECT_EQ(fieldOf([] { plannerConfigFromJson(json::parse(R"({"horizn": 8})")); }), "horizn");
  EXPECT_EQ(fieldOf([] { plannerConfigFromJson(json::parse(R"({"weights": {"Q": [1]}})")); }),
            "weights.Q");
  EXPECT_EQ(fieldOf([] { plannerConfigFromJson(json::parse(R"({"solver": {"tol": 1}})")); }),
            "solver.tol");
}

TEST(PlannerConfigJson, BadMuStrategy) {
  EXPECT_EQ(
      fieldOf([] { plannerConfigFromJson(json::parse(R"({"solver": {"mu_strategy": "x"}})")); }),
      "solver.mu_strategy");
}

TEST(PlannerConfigJson, WeightsOfTheWrongLength) {
  EXPECT_EQ(
      fieldOf([] { plannerConfigFromJson(json::parse(R"({"weights": {"R2": [0, 1e-4, 0]}})")); }),
      "weights.R2");
  EXPECT_EQ(fieldOf([] {
              plannerConfigFromJson(json::parse(R"({"weights": {"Q_terminal": [0, 0, 0.1]}})"));
            }),
            "weights.Q_terminal");
}

TEST(PlannerConfigJson, OutOfRangeValues) {
  EXPECT_EQ(fieldOf([] { plannerConfigFromJson(json::parse(R"({"horizon": 0})")); }), "horizon");
  EXPECT_EQ(fieldOf([] { plannerConfigFromJson(json::parse(R"({"alpha": 1})")); }), "alpha");
  EXPECT_EQ(fieldOf([] { plannerConfigFromJson(json::parse(R"({"d_safe": "0.5"})")); }), "d_safe");
}

}  // namespace
}  // namespace drcmpc::test
