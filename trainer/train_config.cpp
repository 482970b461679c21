#include "trainer/train_config.h"

#include <filesystem>
#include <map>
#include <thread>

#include "io/json_read.h"
#include "io/planner_config_json.h"
#include "io/scenario_json.h"

namespace drcmpc {
namespace {

using nlohmann::json;
using namespace json_read;

template <typename E>
E enumFrom(const json& j, const std::string& field, std::initializer_list<E> values) {
  const std::string s = string(j, field);
  std::string known;
  for (E v : values) {
    if (s == toString(v)) return v;
    known += std::string(known.empty() ? "" : ", ") + toString(v);
  }
  throw FieldError(field, "'" + s + "' is not one of " + known);
}

Scenario caseFrom(const json& j, const std::string& field, const std::string& base_dir) {
  if (j.is_string()) {
    std::filesystem::path p = j.get<std::string>();
    if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
    try {
      return loadScenarioFile(p.string());
    } catch (const FieldError& e) {
      throw FieldError(field + "." + e.field(), std::string(e.what()).substr(e.field().size() + 2));
    }
  }
  try {
    return scenarioFromJson(j);
  } catch (const FieldError& e) {
    throw FieldError(field + "." + e.field(), std::string(e.what()).substr(e.field().size() + 2));
  }
}

int defaultThreads() { return std::max(1, static_cast<int>(std::thread::hardware_concurrency())); }

}  // namespace

TrainConfig trainConfigFromJson(const json& j, const std::string& base_dir) {
  rejectUnknown(j, {"format", "name", "description", "seed", "data", "model", "fit", "planner"},
                "");
  if (!j.contains("format") || string(j["format"], "format") != kTrainFormat)
    throw FieldError("format", std::string("must be \"") + kTrainFormat + "\"");
  TrainConfig c;
  optionalString(j, "name", "", c.name);
  if (auto it = j.find("seed"); it != j.end())
    c.seed = static_cast<std::uint64_t>(integer(*it, "seed", 0, 9007199254740991LL));
  if (!j.contains("data")) throw FieldError("data", "is missing");
  const json& d = j["data"];
  rejectUnknown(d, {"cases", "episodes", "steps", "threads"}, "data");
  if (!d.contains("cases") || !d["cases"].is_array() || d["cases"].empty())
    throw FieldError("data.cases", "must be a non-empty array of scenario files or objects");
  for (size_t k = 0; k < d["cases"].size(); ++k)
    c.cases.push_back(caseFrom(d["cases"][k], "data.cases[" + std::to_string(k) + "]", base_dir));
  optionalInt(d, "episodes", "data", c.episodes, 2, 1000000);
  optionalInt(d, "steps", "data", c.steps, 0, 100000);
  optionalInt(d, "threads", "data", c.threads, 0, 1024);
  if (auto it = j.find("model"); it != j.end()) {
    rejectUnknown(*it, {"frame", "output", "context", "horizon", "dt_s"}, "model");
    if (it->contains("frame"))
      c.spec.frame =
          enumFrom((*it)["frame"], "model.frame", {CkmeFrame::EgoRelativeX, CkmeFrame::Absolute});
    if (it->contains("output"))
      c.spec.output =
          enumFrom((*it)["output"], "model.output", {CkmeOutput::ResidualCv, CkmeOutput::Position});
    if (it->contains("context"))
      c.spec.context = enumFrom((*it)["context"], "model.context",
                                {CkmeContext::Paper, CkmeContext::PaperObstacleVelocity});
    optionalInt(*it, "horizon", "model", c.spec.horizon, 1, 100);
    optionalNumber(*it, "dt_s", "model", c.spec.dt);
  }
  if (auto it = j.find("fit"); it != j.end()) {
    const std::string f = "fit";
    rejectUnknown(
        *it,
        {"samples", "lambda", "input_length_scale", "length_scale_points", "search_restarts",
         "search_budget", "search_evaluation_points", "min_output_length_scale_m",
         "ambiguity_length_scale_m", "random_subsets", "test_fraction", "epsilon"},
        f);
    FitOptions& o = c.fit;
    optionalInt(*it, "samples", f, o.samples, 1, 4096);
    optionalNumber(*it, "lambda", f, o.lambda);
    if (it->contains("input_length_scale"))
      o.input_scale =
          enumFrom((*it)["input_length_scale"], "fit.input_length_scale",
                   {LengthScaleMethod::MarginalLikelihood, LengthScaleMethod::MedianHeuristic});
    optionalInt(*it, "length_scale_points", f, o.length_scale_points, 2, 100000);
    optionalInt(*it, "search_restarts", f, o.search_restarts, 1, 1000);
    optionalInt(*it, "search_budget", f, o.search_budget, 1, 100000000);
    optionalInt(*it, "search_evaluation_points", f, o.search_evaluation_points, 1, 10000000);
    optionalNumber(*it, "min_output_length_scale_m", f, o.min_output_length_scale);
    optionalNumber(*it, "ambiguity_length_scale_m", f, o.ambiguity_length_scale);
    optionalInt(*it, "random_subsets", f, o.random_subsets, 0, 100000);
    optionalNumber(*it, "test_fraction", f, o.test_fraction);
    if (auto e = it->find("epsilon"); e != it->end()) {
      rejectUnknown(*e, {"calibrate", "resamples", "contexts", "confidence", "centre"},
                    "fit.epsilon");
      if (e->contains("centre"))
        o.epsilon_centre = enumFrom((*e)["centre"], "fit.epsilon.centre",
                                    {DrCentre::Distribution, DrCentre::Embedding});
      optionalBool(*e, "calibrate", "fit.epsilon", o.calibrate_epsilon);
      optionalInt(*e, "resamples", "fit.epsilon", o.bootstrap_resamples, 1, 100000);
      optionalInt(*e, "contexts", "fit.epsilon", o.bootstrap_contexts, 1, 100000);
      optionalNumber(*e, "confidence", "fit.epsilon", o.epsilon_confidence);
    }
  }
  if (auto it = j.find("planner"); it != j.end()) {
    try {
      c.planner = plannerConfigFromJson(*it);
      c.planner_json = *it;
    } catch (const FieldError& e) {
      throw FieldError("planner." + e.field(), std::string(e.what()).substr(e.field().size() + 2));
    }
  }
  c.fit.seed = c.seed;
  c.fit.threads = c.threads > 0 ? c.threads : defaultThreads();
  std::string why;
  if (!c.fit.isValid(&why)) {
    // isValid names the option by its C++ name first; report it by its configuration path.
    const std::string option = why.substr(0, why.find(' '));
    static const std::map<std::string, std::string> path = {
        {"bootstrap_resamples", "fit.epsilon.resamples"},
        {"bootstrap_contexts", "fit.epsilon.contexts"},
        {"epsilon_confidence", "fit.epsilon.confidence"},
        {"threads", "data.threads"},
        {"min_output_length_scale", "fit.min_output_length_scale_m"},
        {"ambiguity_length_scale", "fit.ambiguity_length_scale_m"}};
    auto it = path.find(option);
    throw FieldError(it != path.end() ? it->second : "fit." + option, why);
  }
  if (c.spec.horizon != c.planner.horizon)
    throw FieldError("model.horizon", "must equal the planner's horizon (" +
                                          std::to_string(c.planner.horizon) + ")");
  return c;
}

TrainConfig loadTrainConfigFile(const std::string& path) {
  const json j = parseFile(path);
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return trainConfigFromJson(j, dir.empty() ? "." : dir);
}

json toJson(const TrainConfig& c) {
  json cases = json::array();
  for (const Scenario& s : c.cases) cases.push_back(toJson(s));
  const FitOptions& o = c.fit;
  json j = {{"format", kTrainFormat},
            {"name", c.name},
            {"seed", c.seed},
            {"data", {{"cases", cases}, {"episodes", c.episodes}, {"steps", c.steps}}},
            {"model",
             {{"frame", toString(c.spec.frame)},
              {"output", toString(c.spec.output)},
              {"context", toString(c.spec.context)},
              {"horizon", c.spec.horizon},
              {"dt_s", c.spec.dt}}},
            {"fit",
             {{"samples", o.samples},
              {"lambda", o.lambda},
              {"input_length_scale", toString(o.input_scale)},
              {"length_scale_points", o.length_scale_points},
              {"search_restarts", o.search_restarts},
              {"search_budget", o.search_budget},
              {"search_evaluation_points", o.search_evaluation_points},
              {"min_output_length_scale_m", o.min_output_length_scale},
              {"ambiguity_length_scale_m", o.ambiguity_length_scale},
              {"random_subsets", o.random_subsets},
              {"test_fraction", o.test_fraction},
              {"epsilon",
               {{"calibrate", o.calibrate_epsilon},
                {"resamples", o.bootstrap_resamples},
                {"contexts", o.bootstrap_contexts},
                {"confidence", o.epsilon_confidence},
                {"centre", toString(o.epsilon_centre)}}}}}};
  if (!c.planner_json.empty()) j["planner"] = c.planner_json;
  return j;
}

}  // namespace drcmpc
