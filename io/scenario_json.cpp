#include "io/scenario_json.h"

#include "io/json_read.h"

namespace drcmpc {
namespace {

using nlohmann::json;
using namespace json_read;

State stateFromJson(const json& j, const std::string& f) {
  rejectUnknown(j, {"px", "py", "theta", "v"}, f);
  return {number(j, "px", f), number(j, "py", f), number(j, "theta", f), number(j, "v", f)};
}

json stateJson(const State& x) {
  return {{"px", x[kPx]}, {"py", x[kPy]}, {"theta", x[kTheta]}, {"v", x[kV]}};
}

EgoSpec egoFromJson(const json& j) {
  rejectUnknown(j, {"state", "v_ref_mps", "y_ref_m", "lane_changes"}, "ego");
  EgoSpec e;
  if (!j.contains("state")) throw FieldError("ego.state", "is missing");
  e.initial = stateFromJson(j["state"], "ego.state");
  optionalNumber(j, "v_ref_mps", "ego", e.v_ref);
  optionalNumber(j, "y_ref_m", "ego", e.y_ref);
  if (auto it = j.find("lane_changes"); it != j.end()) {
    if (!it->is_array()) throw FieldError("ego.lane_changes", "must be an array");
    for (size_t c = 0; c < it->size(); ++c) {
      const std::string f = "ego.lane_changes[" + std::to_string(c) + "]";
      rejectUnknown((*it)[c], {"t_s", "y_ref_m"}, f);
      e.lane_changes.push_back({number((*it)[c], "t_s", f), number((*it)[c], "y_ref_m", f)});
    }
  }
  return e;
}

ObstacleSpec obstacleFromJson(const json& j, const std::string& f) {
  rejectUnknown(j, {"id", "state", "goal", "v_max_mps", "behavior"}, f);
  ObstacleSpec o;
  optionalString(j, "id", f, o.id);
  if (!j.contains("state")) throw FieldError(f + ".state", "is missing");
  o.initial = stateFromJson(j["state"], f + ".state");
  if (auto it = j.find("goal"); it != j.end()) {
    rejectUnknown(*it, {"px", "py"}, f + ".goal");
    o.goal = {number(*it, "px", f + ".goal"), number(*it, "py", f + ".goal")};
  }
  optionalNumber(j, "v_max_mps", f, o.v_max);
  if (auto it = j.find("behavior"); it != j.end()) {
    try {
      o.behavior = obstacleBehaviorFromName(string(*it, f + ".behavior"));
    } catch (const std::invalid_argument& e) {
      if (dynamic_cast<const FieldError*>(&e)) throw;
      throw FieldError(f + ".behavior", e.what());
    }
  }
  return o;
}

Randomization randomizationFromJson(const json& j) {
  Randomization r;
  rejectUnknown(j, {"ego", "obstacles"}, "randomize");
  if (auto it = j.find("ego"); it != j.end()) {
    const std::string f = "randomize.ego";
    rejectUnknown(*it, {"v_mps", "v_ref_mps", "lane_change"}, f);
    if (it->contains("v_mps")) r.ego.v = distributionFromJson((*it)["v_mps"], f + ".v_mps");
    if (it->contains("v_ref_mps"))
      r.ego.v_ref = distributionFromJson((*it)["v_ref_mps"], f + ".v_ref_mps");
    if (auto lc = it->find("lane_change"); lc != it->end()) {
      const std::string g = f + ".lane_change";
      rejectUnknown(*lc, {"probability", "t_s", "lane_sum_m"}, g);
      optionalNumber(*lc, "probability", g, r.ego.lane_change_probability);
      if (lc->contains("t_s")) r.ego.lane_change_t = distributionFromJson((*lc)["t_s"], g + ".t_s");
      optionalNumber(*lc, "lane_sum_m", g, r.ego.lane_sum);
    }
  }
  if (auto it = j.find("obstacles"); it != j.end()) {
    if (!it->is_array()) throw FieldError("randomize.obstacles", "must be an array");
    for (size_t o = 0; o < it->size(); ++o) {
      const std::string f = "randomize.obstacles[" + std::to_string(o) + "]";
      rejectUnknown((*it)[o], {"px_m", "v_mps"}, f);
      ObstacleRandomization ro;
      if ((*it)[o].contains("px_m")) ro.px = distributionFromJson((*it)[o]["px_m"], f + ".px_m");
      if ((*it)[o].contains("v_mps")) ro.v = distributionFromJson((*it)[o]["v_mps"], f + ".v_mps");
      r.obstacles.push_back(ro);
    }
  }
  return r;
}

}  // namespace

Distribution distributionFromJson(const json& j, const std::string& f) {
  if (j.is_number()) return Distribution::fixed(toNumber(j, f));
  if (!j.is_object())
    throw FieldError(f, "must be a number, {\"uniform\": [lo, hi]} or {\"normal\": {...}}");
  rejectUnknown(j, {"uniform", "normal", "min", "max"}, f);
  Distribution d;
  if (j.contains("uniform") == j.contains("normal"))
    throw FieldError(f, "needs exactly one of \"uniform\" and \"normal\"");
  if (auto it = j.find("uniform"); it != j.end()) {
    if (!it->is_array() || it->size() != 2)
      throw FieldError(f + ".uniform", "must be an array [lo, hi]");
    if (j.contains("min") || j.contains("max"))
      throw FieldError(f, "min/max apply to \"normal\" only (uniform has its bounds)");
    d.kind = Distribution::Kind::Uniform;
    d.lo = toNumber((*it)[0], f + ".uniform[0]");
    d.hi = toNumber((*it)[1], f + ".uniform[1]");
    if (d.lo > d.hi) throw FieldError(f + ".uniform", "must satisfy lo <= hi");
  } else {
    const json& n = j["normal"];
    rejectUnknown(n, {"mean", "std"}, f + ".normal");
    d.kind = Distribution::Kind::Normal;
    d.mean = number(n, "mean", f + ".normal");
    d.stddev = number(n, "std", f + ".normal");
    if (d.stddev < 0.0) throw FieldError(f + ".normal.std", "must be >= 0");
    optionalNumber(j, "min", f, d.lo);
    optionalNumber(j, "max", f, d.hi);
    if (d.lo > d.hi) throw FieldError(f, "must satisfy min <= max");
  }
  return d;
}

json toJson(const Distribution& d) {
  switch (d.kind) {
    case Distribution::Kind::Fixed:
      return d.value;
    case Distribution::Kind::Uniform:
      return {{"uniform", {d.lo, d.hi}}};
    case Distribution::Kind::Normal: {
      json j = {{"normal", {{"mean", d.mean}, {"std", d.stddev}}}};
      if (d.lo > -1e300) j["min"] = d.lo;
      if (d.hi < 1e300) j["max"] = d.hi;
      return j;
    }
  }
  return nullptr;
}

Scenario scenarioFromJson(const json& j) {
  rejectUnknown(j,
                {"format", "name", "description", "steps", "d_safe_m2", "ego", "obstacles",
                 "obstacle_mpc", "observation_noise", "randomize"},
                "");
  if (!j.contains("format")) throw FieldError("format", "is missing");
  if (string(j["format"], "format") != kScenarioFormat)
    throw FieldError("format", std::string("must be \"") + kScenarioFormat + "\"");
  Scenario s;
  if (!j.contains("name")) throw FieldError("name", "is missing");
  s.name = string(j["name"], "name");
  optionalString(j, "description", "", s.description);
  optionalInt(j, "steps", "", s.steps, 1, 100000);
  optionalNumber(j, "d_safe_m2", "", s.d_safe);
  if (!j.contains("ego")) throw FieldError("ego", "is missing");
  s.ego = egoFromJson(j["ego"]);
  if (auto it = j.find("obstacles"); it != j.end()) {
    if (!it->is_array()) throw FieldError("obstacles", "must be an array");
    for (size_t o = 0; o < it->size(); ++o)
      s.obstacles.push_back(obstacleFromJson((*it)[o], "obstacles[" + std::to_string(o) + "]"));
  }
  if (auto it = j.find("obstacle_mpc"); it != j.end()) {
    rejectUnknown(*it, {"goal_weight_x", "goal_weight_y"}, "obstacle_mpc");
    optionalNumber(*it, "goal_weight_x", "obstacle_mpc", s.obstacle_mpc.goal_x);
    optionalNumber(*it, "goal_weight_y", "obstacle_mpc", s.obstacle_mpc.goal_y);
  }
  if (auto it = j.find("observation_noise"); it != j.end()) {
    const std::string f = "observation_noise";
    rejectUnknown(*it, {"position_std_m", "heading_std_rad", "speed_std_mps"}, f);
    optionalNumber(*it, "position_std_m", f, s.noise.position);
    optionalNumber(*it, "heading_std_rad", f, s.noise.heading);
    optionalNumber(*it, "speed_std_mps", f, s.noise.speed);
  }
  if (auto it = j.find("randomize"); it != j.end()) s.randomize = randomizationFromJson(*it);
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    // validate() says "field: reason"; keep the field for FieldError.
    const std::string what = e.what();
    const size_t colon = what.find(": ");
    throw FieldError(what.substr(0, colon),
                     colon == std::string::npos ? what : what.substr(colon + 2));
  }
  return s;
}

json toJson(const Scenario& s) {
  json lane_changes = json::array();
  for (const LaneChange& c : s.ego.lane_changes)
    lane_changes.push_back({{"t_s", c.t}, {"y_ref_m", c.y_ref}});
  json obstacles = json::array();
  for (const ObstacleSpec& o : s.obstacles)
    obstacles.push_back({{"id", o.id},
                         {"state", stateJson(o.initial)},
                         {"goal", {{"px", o.goal[0]}, {"py", o.goal[1]}}},
                         {"v_max_mps", o.v_max},
                         {"behavior", toString(o.behavior)}});
  json j = {{"format", kScenarioFormat},
            {"name", s.name},
            {"description", s.description},
            {"steps", s.steps},
            {"d_safe_m2", s.d_safe},
            {"ego",
             {{"state", stateJson(s.ego.initial)},
              {"v_ref_mps", s.ego.v_ref},
              {"y_ref_m", s.ego.y_ref},
              {"lane_changes", lane_changes}}},
            {"obstacles", obstacles},
            {"obstacle_mpc",
             {{"goal_weight_x", s.obstacle_mpc.goal_x}, {"goal_weight_y", s.obstacle_mpc.goal_y}}},
            {"observation_noise",
             {{"position_std_m", s.noise.position},
              {"heading_std_rad", s.noise.heading},
              {"speed_std_mps", s.noise.speed}}}};
  if (!s.randomize.empty()) {
    json ego = json::object();
    if (s.randomize.ego.v) ego["v_mps"] = toJson(*s.randomize.ego.v);
    if (s.randomize.ego.v_ref) ego["v_ref_mps"] = toJson(*s.randomize.ego.v_ref);
    ego["lane_change"] = {{"probability", s.randomize.ego.lane_change_probability},
                          {"t_s", toJson(s.randomize.ego.lane_change_t)},
                          {"lane_sum_m", s.randomize.ego.lane_sum}};
    json obs = json::array();
    for (const ObstacleRandomization& o : s.randomize.obstacles) {
      json r = json::object();
      if (o.px) r["px_m"] = toJson(*o.px);
      if (o.v) r["v_mps"] = toJson(*o.v);
      obs.push_back(r);
    }
    j["randomize"] = {{"ego", ego}, {"obstacles", obs}};
  }
  return j;
}

Scenario loadScenarioFile(const std::string& path) {
  const json j = json_read::parseFile(path);
  try {
    return scenarioFromJson(j);
  } catch (const FieldError& e) {
    throw FieldError(e.field(),
                     std::string(e.what()).substr(e.field().size() + 2) + " (in '" + path + "')");
  }
}

}  // namespace drcmpc
