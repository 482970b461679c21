#include "study/study_config_json.h"

#include "io/json_read.h"
#include "io/planner_config_json.h"
#include "io/scenario_json.h"

namespace drcmpc {
namespace {

using nlohmann::json;
using namespace json_read;
namespace fs = std::filesystem;

std::string resolve(const fs::path& base, const std::string& path) {
  const fs::path p(path);
  return (p.is_absolute() ? p : base / p).lexically_normal().string();
}

const json& requireArray(const json& j, const char* key, const std::string& field) {
  auto it = j.find(key);
  if (it == j.end()) throw FieldError(field, "is missing");
  if (!it->is_array()) throw FieldError(field, "must be an array");
  return *it;
}

ObstacleBehavior behaviorFrom(const json& v, const std::string& field) {
  try {
    return obstacleBehaviorFromName(string(v, field));
  } catch (const FieldError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw FieldError(field, e.what());
  }
}

std::uint64_t seedFrom(const json& v, const std::string& field) {
  if (!v.is_number_integer() ||
      (v.is_number_integer() && !v.is_number_unsigned() && v.get<long long>() < 0))
    throw FieldError(field, "must be a whole number >= 0");
  return v.get<std::uint64_t>();
}

std::vector<ObstacleRandomization> obstacleDraws(const json& j, const std::string& f) {
  rejectUnknown(j, {"obstacles"}, f);
  std::vector<ObstacleRandomization> out;
  const json& obs = requireArray(j, "obstacles", f + ".obstacles");
  for (size_t o = 0; o < obs.size(); ++o) {
    const std::string g = f + ".obstacles[" + std::to_string(o) + "]";
    rejectUnknown(obs[o], {"px_m", "v_mps"}, g);
    ObstacleRandomization r;
    if (obs[o].contains("px_m")) r.px = distributionFromJson(obs[o]["px_m"], g + ".px_m");
    if (obs[o].contains("v_mps")) r.v = distributionFromJson(obs[o]["v_mps"], g + ".v_mps");
    out.push_back(r);
  }
  return out;
}

StudyScenario scenarioEntry(const json& j, const std::string& f, const fs::path& base) {
  rejectUnknown(j, {"label", "file", "scenario", "source", "figure_behavior", "randomize"}, f);
  StudyScenario s;
  if (!j.contains("label")) throw FieldError(f + ".label", "is missing");
  s.label = string(j["label"], f + ".label");
  if (j.contains("file") == j.contains("scenario"))
    throw FieldError(f, "needs exactly one of \"file\" (a scenario file) and \"scenario\"");
  if (j.contains("file")) {
    s.source = resolve(base, string(j["file"], f + ".file"));
    try {
      s.scenario = loadScenarioFile(s.source);
    } catch (const FieldError& e) {
      throw FieldError(f + ".file", "'" + s.source + "': " + e.what());
    }
  } else {
    try {
      s.scenario = scenarioFromJson(j["scenario"]);
    } catch (const FieldError& e) {
      throw FieldError(f + ".scenario." + e.field(), e.what());
    }
    optionalString(j, "source", f, s.source);
  }
  if (j.contains("figure_behavior"))
    s.figure_behavior = behaviorFrom(j["figure_behavior"], f + ".figure_behavior");
  if (j.contains("randomize")) {
    s.scenario.randomize.obstacles = obstacleDraws(j["randomize"], f + ".randomize");
    if (s.scenario.randomize.obstacles.size() > s.scenario.obstacles.size())
      throw FieldError(f + ".randomize.obstacles",
                       "has " + std::to_string(s.scenario.randomize.obstacles.size()) +
                           " entries but the scenario has " +
                           std::to_string(s.scenario.obstacles.size()) + " obstacles");
  }
  return s;
}

ModelReference modelEntry(const json& j, const fs::path& base) {
  const std::string f = "model";
  rejectUnknown(j, {"file", "store", "name", "fixture"}, f);
  ModelReference m;
  const int kinds = static_cast<int>(j.contains("file")) + static_cast<int>(j.contains("store")) +
                    static_cast<int>(j.contains("fixture"));
  if (kinds != 1)
    throw FieldError(f, "needs exactly one of \"file\", \"store\" (with \"name\") and \"fixture\"");
  if (j.contains("file")) {
    if (j.contains("name")) throw FieldError("model.name", "goes with \"store\" only");
    m.kind = ModelReference::Kind::File;
    m.path = resolve(base, string(j["file"], "model.file"));
  } else if (j.contains("store")) {
    m.kind = ModelReference::Kind::Store;
    m.path = resolve(base, string(j["store"], "model.store"));
    if (!j.contains("name")) throw FieldError("model.name", "is missing (a store needs a name)");
    parseModelName(string(j["name"], "model.name"), "model.name", m.name, m.version);
  } else {
    if (j.contains("name")) throw FieldError("model.name", "goes with \"store\" only");
    m.kind = ModelReference::Kind::Fixture;
    const json& fx = j["fixture"];
    rejectUnknown(fx, {"samples", "seed"}, "model.fixture");
    optionalInt(fx, "samples", "model.fixture", m.fixture_samples, 1, 4096);
    if (fx.contains("seed")) m.fixture_seed = seedFrom(fx["seed"], "model.fixture.seed");
  }
  return m;
}

NsSweep nsSweepEntry(const json& j) {
  const std::string f = "ns_sweep";
  rejectUnknown(j, {"samples", "runs", "scenario", "behavior", "epsilon", "fixture_seed"}, f);
  NsSweep n;
  const json& samples = requireArray(j, "samples", f + ".samples");
  if (samples.empty()) throw FieldError(f + ".samples", "needs at least one N_s");
  for (size_t k = 0; k < samples.size(); ++k)
    n.samples.push_back(
        static_cast<int>(integer(samples[k], f + ".samples[" + std::to_string(k) + "]", 1, 4096)));
  optionalInt(j, "runs", f, n.runs, 1, 100000);
  if (!j.contains("scenario")) throw FieldError(f + ".scenario", "is missing");
  n.scenario = string(j["scenario"], f + ".scenario");
  if (j.contains("behavior")) n.behavior = behaviorFrom(j["behavior"], f + ".behavior");
  optionalNumber(j, "epsilon", f, n.epsilon);
  if (j.contains("fixture_seed")) n.fixture_seed = seedFrom(j["fixture_seed"], f + ".fixture_seed");
  return n;
}

json modelJson(const ModelReference& m) {
  switch (m.kind) {
    case ModelReference::Kind::None:
      return nullptr;
    case ModelReference::Kind::File:
      return {{"file", m.path}};
    case ModelReference::Kind::Store:
      return {{"store", m.path},
              {"name", m.name + (m.version ? "@" + std::to_string(*m.version) : std::string())}};
    case ModelReference::Kind::Fixture:
      return {{"fixture", {{"samples", m.fixture_samples}, {"seed", m.fixture_seed}}}};
  }
  return nullptr;
}

}  // namespace

void parseModelName(const std::string& text, const std::string& field, std::string& name,
                    std::optional<int>& version) {
  const size_t at = text.find('@');
  name = text.substr(0, at);
  version.reset();
  if (name.empty()) throw FieldError(field, "must be NAME or NAME@VERSION, got '" + text + "'");
  if (at == std::string::npos) return;
  const std::string v = text.substr(at + 1);
  if (v.empty() || v.size() > 9 || v.find_first_not_of("0123456789") != std::string::npos ||
      std::stoi(v) < 1)
    throw FieldError(field, "the version after '@' must be a whole number >= 1, got '" + v + "'");
  version = std::stoi(v);
}

StudyConfig studyConfigFromJson(const json& j, const fs::path& base) {
  rejectUnknown(j, {"format",   "name",           "description",       "comment",       "seed",
                    "runs",     "steps",          "nominal_runs",      "scenarios",     "planners",
                    "epsilons", "figure_epsilon", "behaviors",         "epsilon_model", "supports",
                    "model",    "planner_config", "solver_deadline_s", "mmd",           "ns_sweep"},
                "");
  if (!j.contains("format") || j["format"] != kStudyFormat)
    throw FieldError("format", std::string("must be \"") + kStudyFormat + "\"");
  StudyConfig c;
  if (!j.contains("name")) throw FieldError("name", "is missing");
  c.name = string(j["name"], "name");
  optionalString(j, "description", "", c.description);
  if (j.contains("seed")) c.seed = seedFrom(j["seed"], "seed");
  optionalInt(j, "runs", "", c.runs, 1, 100000);
  optionalInt(j, "steps", "", c.steps, 1, 100000);
  optionalBool(j, "nominal_runs", "", c.nominal_runs);

  const json& scenarios = requireArray(j, "scenarios", "scenarios");
  for (size_t s = 0; s < scenarios.size(); ++s)
    c.scenarios.push_back(
        scenarioEntry(scenarios[s], "scenarios[" + std::to_string(s) + "]", base));

  const json& planners = requireArray(j, "planners", "planners");
  for (size_t p = 0; p < planners.size(); ++p) {
    const std::string f = "planners[" + std::to_string(p) + "]";
    try {
      c.planners.push_back(plannerKindFromName(string(planners[p], f)));
    } catch (const FieldError&) {
      throw;
    } catch (const std::invalid_argument& e) {
      throw FieldError(f, e.what());
    }
  }
  if (j.contains("epsilons")) {
    const json& eps = requireArray(j, "epsilons", "epsilons");
    c.epsilons.clear();
    for (size_t e = 0; e < eps.size(); ++e)
      c.epsilons.push_back(toNumber(eps[e], "epsilons[" + std::to_string(e) + "]"));
  }
  if (j.contains("figure_epsilon"))
    c.figure_epsilon = toNumber(j["figure_epsilon"], "figure_epsilon");
  if (j.contains("epsilon_model")) {
    if (!j["epsilon_model"].is_boolean())
      throw FieldError("epsilon_model", "must be true or false");
    c.epsilon_model = j["epsilon_model"].get<bool>();
  }
  if (j.contains("supports")) {
    const json& sup = requireArray(j, "supports", "supports");
    c.supports.clear();
    for (size_t k = 0; k < sup.size(); ++k) {
      const std::string f = "supports[" + std::to_string(k) + "]";
      if (!sup[k].is_string() || (sup[k] != "samples" && sup[k] != "reachable"))
        throw FieldError(f, "must be \"samples\" or \"reachable\"");
      c.supports.push_back(sup[k] == "reachable" ? DrSupport::Reachable : DrSupport::Samples);
    }
  }
  const json& behaviors = requireArray(j, "behaviors", "behaviors");
  for (size_t b = 0; b < behaviors.size(); ++b)
    c.behaviors.push_back(behaviorFrom(behaviors[b], "behaviors[" + std::to_string(b) + "]"));
  if (j.contains("model") && !j["model"].is_null()) c.model = modelEntry(j["model"], base);

  if (auto it = j.find("planner_config"); it != j.end()) {
    json pc;
    if (it->is_string()) {
      const std::string path = resolve(base, it->get<std::string>());
      try {
        pc = parseFile(path);
      } catch (const FieldError& e) {
        throw FieldError("planner_config", e.what());
      }
    } else if (it->is_object()) {
      pc = *it;
    } else {
      throw FieldError("planner_config", "must be a file path or an object");
    }
    try {
      c.planner_config = plannerConfigFromJson(pc);
    } catch (const FieldError& e) {
      throw FieldError("planner_config." + e.field(), e.what());
    }
    c.planner_config_json = pc.dump();
  }
  if (j.contains("solver_deadline_s"))
    c.solver_deadline_s = toNumber(j["solver_deadline_s"], "solver_deadline_s");
  if (auto it = j.find("mmd"); it != j.end()) {
    rejectUnknown(*it, {"planners"}, "mmd");
    const json& mp = requireArray(*it, "planners", "mmd.planners");
    c.mmd_planners.clear();
    for (size_t m = 0; m < mp.size(); ++m)
      c.mmd_planners.push_back(string(mp[m], "mmd.planners[" + std::to_string(m) + "]"));
  }
  if (j.contains("ns_sweep")) c.ns_sweep = nsSweepEntry(j["ns_sweep"]);
  c.validate();
  return c;
}

StudyConfig loadStudyConfig(const std::string& path) {
  const json j = parseFile(path);
  return studyConfigFromJson(j, fs::absolute(fs::path(path)).parent_path());
}

json toJson(const StudyConfig& c) {
  json scenarios = json::array();
  for (const StudyScenario& s : c.scenarios)
    scenarios.push_back({{"label", s.label},
                         {"source", s.source},
                         {"figure_behavior", toString(s.figure_behavior)},
                         {"scenario", toJson(s.scenario)}});
  json planners = json::array(), behaviors = json::array();
  for (PlannerKind p : c.planners) planners.push_back(toString(p));
  for (ObstacleBehavior b : c.behaviors) behaviors.push_back(toString(b));
  json j = {{"format", kStudyFormat},
            {"name", c.name},
            {"description", c.description},
            {"seed", c.seed},
            {"runs", c.runs},
            {"steps", c.steps},
            {"nominal_runs", c.nominal_runs},
            {"scenarios", scenarios},
            {"planners", planners},
            {"epsilons", c.epsilons},
            {"behaviors", behaviors},
            {"planner_config", json::parse(c.planner_config_json)},
            {"mmd", {{"planners", c.mmd_planners}}}};
  if (c.figure_epsilon) j["figure_epsilon"] = *c.figure_epsilon;
  if (c.epsilon_model) j["epsilon_model"] = true;
  if (c.supports.size() != 1 || c.supports[0] != DrSupport::Samples) {
    json sup = json::array();
    for (DrSupport v : c.supports) sup.push_back(toString(v));
    j["supports"] = sup;
  }
  if (c.model.kind != ModelReference::Kind::None) j["model"] = modelJson(c.model);
  if (c.solver_deadline_s) j["solver_deadline_s"] = *c.solver_deadline_s;
  if (c.ns_sweep.enabled())
    j["ns_sweep"] = {{"samples", c.ns_sweep.samples},   {"runs", c.ns_sweep.runs},
                     {"scenario", c.ns_sweep.scenario}, {"behavior", toString(c.ns_sweep.behavior)},
                     {"epsilon", c.ns_sweep.epsilon},   {"fixture_seed", c.ns_sweep.fixture_seed}};
  return j;
}

}  // namespace drcmpc
