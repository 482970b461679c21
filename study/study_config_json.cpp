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

// A model reference under the field f ("model", or "dial.models[0]": a dial entry, which also
// holds its label and runs).
ModelReference modelEntry(const json& j, const fs::path& base, const std::string& f,
                          bool dial_entry = false) {
  if (dial_entry)
    rejectUnknown(j, {"label", "runs", "scenarios", "file", "store", "name", "fixture"}, f);
  else
    rejectUnknown(j, {"file", "store", "name", "fixture"}, f);
  ModelReference m;
  const int kinds = static_cast<int>(j.contains("file")) + static_cast<int>(j.contains("store")) +
                    static_cast<int>(j.contains("fixture"));
  if (kinds != 1)
    throw FieldError(f, "needs exactly one of \"file\", \"store\" (with \"name\") and \"fixture\"");
  if (j.contains("file")) {
    if (j.contains("name")) throw FieldError(f + ".name", "goes with \"store\" only");
    m.kind = ModelReference::Kind::File;
    m.path = resolve(base, string(j["file"], f + ".file"));
  } else if (j.contains("store")) {
    m.kind = ModelReference::Kind::Store;
    m.path = resolve(base, string(j["store"], f + ".store"));
    if (!j.contains("name")) throw FieldError(f + ".name", "is missing (a store needs a name)");
    parseModelName(string(j["name"], f + ".name"), f + ".name", m.name, m.version);
  } else {
    if (j.contains("name")) throw FieldError(f + ".name", "goes with \"store\" only");
    m.kind = ModelReference::Kind::Fixture;
    const json& fx = j["fixture"];
    rejectUnknown(fx, {"samples", "seed"}, f + ".fixture");
    optionalInt(fx, "samples", f + ".fixture", m.fixture_samples, 1, 4096);
    if (fx.contains("seed")) m.fixture_seed = seedFrom(fx["seed"], f + ".fixture.seed");
  }
  return m;
}

std::vector<DrSupport> supportsFrom(const json& j, const char* key, const std::string& f) {
  const json& sup = requireArray(j, key, f);
  std::vector<DrSupport> out;
  for (size_t k = 0; k < sup.size(); ++k) {
    const std::string g = f + "[" + std::to_string(k) + "]";
    if (!sup[k].is_string() || (sup[k] != "samples" && sup[k] != "reachable"))
      throw FieldError(g, "must be \"samples\" or \"reachable\"");
    out.push_back(sup[k] == "reachable" ? DrSupport::Reachable : DrSupport::Samples);
  }
  return out;
}

std::vector<double> numbersFrom(const json& j, const char* key, const std::string& f) {
  const json& a = requireArray(j, key, f);
  std::vector<double> out;
  for (size_t k = 0; k < a.size(); ++k)
    out.push_back(toNumber(a[k], f + "[" + std::to_string(k) + "]"));
  return out;
}

// The dial (StudyConfig::dial); study_pc: the study's planner_config as read, which each variant's
// override is merged into (a JSON merge patch, RFC 7386); its runs default to the study's.
DialSweep dialEntry(const json& j, const fs::path& base, const json& study_pc, int study_runs) {
  const std::string f = "dial";
  rejectUnknown(j, {"epsilons", "supports", "runs", "models", "variants"}, f);
  DialSweep d;
  d.epsilons = numbersFrom(j, "epsilons", f + ".epsilons");
  if (j.contains("supports")) d.supports = supportsFrom(j, "supports", f + ".supports");
  d.runs = study_runs;
  optionalInt(j, "runs", f, d.runs, 1, 100000);
  if (j.contains("models")) {
    const json& models = requireArray(j, "models", f + ".models");
    for (size_t m = 0; m < models.size(); ++m) {
      const std::string g = f + ".models[" + std::to_string(m) + "]";
      requireObject(models[m], g);
      DialModel dm;
      if (!models[m].contains("label")) throw FieldError(g + ".label", "is missing");
      dm.label = string(models[m]["label"], g + ".label");
      if (models[m].contains("runs")) {
        int runs = 0;
        optionalInt(models[m], "runs", g, runs, 1, 100000);
        dm.runs = runs;
      }
      if (models[m].contains("scenarios")) {
        const json& sc = requireArray(models[m], "scenarios", g + ".scenarios");
        for (size_t k = 0; k < sc.size(); ++k)
          dm.scenarios.push_back(string(sc[k], g + ".scenarios[" + std::to_string(k) + "]"));
      }
      dm.model = modelEntry(models[m], base, g, true);
      d.models.push_back(dm);
    }
  }
  if (j.contains("variants")) {
    const json& variants = requireArray(j, "variants", f + ".variants");
    for (size_t v = 0; v < variants.size(); ++v) {
      const std::string g = f + ".variants[" + std::to_string(v) + "]";
      requireObject(variants[v], g);
      rejectUnknown(variants[v], {"label", "planner_config"}, g);
      DialVariant dv;
      if (!variants[v].contains("label")) throw FieldError(g + ".label", "is missing");
      dv.label = string(variants[v]["label"], g + ".label");
      if (!variants[v].contains("planner_config") || !variants[v]["planner_config"].is_object())
        throw FieldError(g + ".planner_config", "must be an object (the fields to override)");
      const json& patch = variants[v]["planner_config"];
      json merged = study_pc;
      merged.merge_patch(patch);
      try {
        dv.planner_config = plannerConfigFromJson(merged);
      } catch (const FieldError& e) {
        throw FieldError(g + ".planner_config." + e.field(), e.what());
      }
      dv.planner_config_json = patch.dump();
      d.variants.push_back(dv);
    }
  }
  return d;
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
    case ModelReference::Kind::Store: {
      std::string name = m.name;
      if (m.version) {  // appended piece by piece: GCC 12's -Wrestrict misfires (bug 105329)
        name += '@';
        name += std::to_string(*m.version);
      }
      return {{"store", m.path}, {"name", name}};
    }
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
                    "model",    "planner_config", "solver_deadline_s", "mmd",           "ns_sweep",
                    "dial"},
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
  if (j.contains("epsilons")) c.epsilons = numbersFrom(j, "epsilons", "epsilons");
  if (j.contains("figure_epsilon"))
    c.figure_epsilon = toNumber(j["figure_epsilon"], "figure_epsilon");
  if (j.contains("epsilon_model")) {
    if (!j["epsilon_model"].is_boolean())
      throw FieldError("epsilon_model", "must be true or false");
    c.epsilon_model = j["epsilon_model"].get<bool>();
  }
  if (j.contains("supports")) c.supports = supportsFrom(j, "supports", "supports");
  const json& behaviors = requireArray(j, "behaviors", "behaviors");
  for (size_t b = 0; b < behaviors.size(); ++b)
    c.behaviors.push_back(behaviorFrom(behaviors[b], "behaviors[" + std::to_string(b) + "]"));
  if (j.contains("model") && !j["model"].is_null()) c.model = modelEntry(j["model"], base, "model");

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
  if (j.contains("dial"))
    c.dial = dialEntry(j["dial"], base, json::parse(c.planner_config_json), c.runs);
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
  if (c.dial.enabled()) {
    json sup = json::array(), models = json::array(), variants = json::array();
    for (DrSupport v : c.dial.supports) sup.push_back(toString(v));
    for (const DialModel& m : c.dial.models) {
      json e = modelJson(m.model);
      e["label"] = m.label;
      if (m.runs) e["runs"] = *m.runs;
      if (!m.scenarios.empty()) e["scenarios"] = m.scenarios;
      models.push_back(e);
    }
    for (const DialVariant& v : c.dial.variants)
      variants.push_back(
          {{"label", v.label}, {"planner_config", json::parse(v.planner_config_json)}});
    j["dial"] = {{"epsilons", c.dial.epsilons},
                 {"supports", sup},
                 {"runs", c.dial.runs},
                 {"models", models},
                 {"variants", variants}};
  }
  return j;
}

}  // namespace drcmpc
