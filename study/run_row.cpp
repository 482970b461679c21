#include "study/run_row.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/episode_log.h"
#include "io/json_read.h"
#include "study/stats.h"

namespace drcmpc {
namespace {

using nlohmann::json;
using namespace json_read;

RunRow rowFrame(const RunSpec& spec, const StudyConfig& c, std::optional<int> model_ns) {
  RunRow r;
  const StudyScenario& s = c.scenarios[spec.scenario];
  r.key = spec.key;
  r.scenario_label = s.label;
  r.scenario = s.scenario.name;
  r.setting = spec.setting;
  if (spec.setting.ns)
    r.n_s = spec.setting.ns;
  else if (spec.setting.planner != PlannerKind::Nmpc)
    r.n_s = model_ns;  // the caller's: the model this setting plans with
  r.behavior = toString(spec.behavior);
  r.run = spec.run;
  r.seed = spec.seed;
  r.d_safe = s.scenario.d_safe;
  for (const ObstacleSpec& o : s.scenario.obstacles) r.obstacle_ids.push_back(o.id);
  return r;
}

const json& recordOf(const std::vector<json>& records, const char* kind) {
  for (const json& r : records)
    if (r.is_object() && r.value("record", "") == kind) return r;
  throw FieldError(std::string("log.") + kind, "record is missing");
}

std::optional<double> laneChangeTime(const std::vector<State>& ego, double dt) {
  if (ego.empty()) return std::nullopt;
  const double y0 = ego.front()[kPy];
  for (size_t k = 1; k < ego.size(); ++k) {
    const double a = std::abs(ego[k - 1][kPy] - y0), b = std::abs(ego[k][kPy] - y0);
    if (b >= kLaneChangeOffset) {
      const double frac = b > a ? (kLaneChangeOffset - a) / (b - a) : 1.0;
      return (static_cast<double>(k - 1) + std::clamp(frac, 0.0, 1.0)) * dt;
    }
  }
  return std::nullopt;
}

json optionalJson(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

std::optional<double> optionalFrom(const json& j, const char* key, const std::string& f) {
  auto it = j.find(key);
  if (it == j.end() || it->is_null()) return std::nullopt;
  return toNumber(*it, join(f, key));
}

json stateJson(const State& x) {
  return {{"px", x[kPx]}, {"py", x[kPy]}, {"theta", x[kTheta]}, {"v", x[kV]}};
}

State stateFrom(const json& j, const std::string& f) {
  return {number(j, "px", f), number(j, "py", f), number(j, "theta", f), number(j, "v", f)};
}

json pathJson(const std::vector<Eigen::Vector2d>& p) {
  json a = json::array();
  for (const Eigen::Vector2d& q : p) a.push_back({q[0], q[1]});
  return a;
}

std::vector<Eigen::Vector2d> pathFrom(const json& j, const std::string& f) {
  if (!j.is_array()) throw FieldError(f, "must be an array of [x, y]");
  std::vector<Eigen::Vector2d> out;
  for (size_t k = 0; k < j.size(); ++k) {
    const std::string g = f + "[" + std::to_string(k) + "]";
    if (!j[k].is_array() || j[k].size() != 2) throw FieldError(g, "must be [x, y]");
    out.emplace_back(toNumber(j[k][0], g + "[0]"), toNumber(j[k][1], g + "[1]"));
  }
  return out;
}

void collectNumbers(const json& j, std::vector<double>& out) {
  if (j.is_number()) {
    out.push_back(j.get<double>());
  } else if (j.is_array()) {
    for (const json& v : j) collectNumbers(v, out);
  }
}

void collectReported(const json& j, const std::string& key, std::vector<double>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (it.key() == key)
        collectNumbers(*it, out);
      else
        collectReported(*it, key, out);
  } else if (j.is_array()) {
    for (const json& v : j) collectReported(v, key, out);
  }
}

std::optional<double> medianOf(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  return median(std::move(v));
}

}  // namespace

std::vector<double> reportedValues(const json& response, const std::string& key) {
  std::vector<double> out;
  collectReported(response, key, out);
  return out;
}

RunRow runRowFromLog(const RunSpec& spec, const StudyConfig& c, std::optional<int> model_ns,
                     const std::vector<json>& records) {
  RunRow r = rowFrame(spec, c, model_ns);
  const json& header = recordOf(records, "header");
  const json& summary = recordOf(records, "summary");
  const double dt = number(header, "dt_s", "log.header");
  const std::vector<EpisodeTrajectories> traj = trajectoriesFromRecords(records);
  if (traj.size() != 1) throw FieldError("log", "must hold exactly one episode");
  const EpisodeTrajectories& t = traj.front();
  if (t.agent_ids.size() != r.obstacle_ids.size() + 1)
    throw FieldError("log.header.agents", "does not match the scenario's obstacles");

  r.steps = static_cast<int>(integer(summary.at("steps"), "log.summary.steps", 0, 100000000));
  r.ego_initial = t.states[0].front();
  for (size_t a = 0; a < t.states.size(); ++a) {
    std::vector<Eigen::Vector2d> path;
    for (const State& x : t.states[a]) path.push_back(x.head<2>());
    if (a == 0) {
      r.ego_path = std::move(path);
    } else {
      r.obstacle_initial.push_back(t.states[a].front());
      r.obstacle_paths.push_back(std::move(path));
    }
  }
  r.lane_change_t = laneChangeTime(t.states[0], dt);

  const json& min_d = summary.at("min_distance_m");
  const json& first = summary.at("first_violation_t_s");
  for (const std::string& id : r.obstacle_ids) {
    r.min_distance.push_back(number(min_d, id.c_str(), "log.summary.min_distance_m"));
    r.first_violation_t.push_back(
        optionalFrom(first, id.c_str(), "log.summary.first_violation_t_s"));
    r.min_distance_any =
        std::min(r.min_distance_any.value_or(r.min_distance.back()), r.min_distance.back());
  }
  if (!summary.at("violation").is_boolean())
    throw FieldError("log.summary.violation", "must be true or false");
  r.violation = summary["violation"].get<bool>();
  for (auto it = summary.at("statuses").begin(); it != summary["statuses"].end(); ++it)
    r.statuses[it.key()] = static_cast<int>(integer(*it, "log.summary.statuses", 0, 100000000));
  const json& ms = summary.at("solve_ms");
  r.solve_ms_median = number(ms, "median", "log.summary.solve_ms");
  r.solve_ms_p90 = number(ms, "p90", "log.summary.solve_ms");
  r.solve_ms_max = number(ms, "max", "log.summary.solve_ms");
  r.iterations_median = number(summary, "iterations_median", "log.summary");

  std::vector<double> saturation, to_distributions;
  for (const json& rec : records) {
    if (rec.value("record", "") != "step") continue;
    const json& resp = rec.at("response");
    collectReported(resp, "saturation_radius", saturation);
    collectReported(resp, "distance_to_distributions", to_distributions);
    r.solve_ms_steps.push_back(number(resp, "solve_ms", "log.step.response"));
    r.iterations_steps.push_back(static_cast<int>(
        integer(resp.at("iterations"), "log.step.response.iterations", 0, 100000000)));
    if (resp.value("solver_status", "") == "time_limit") ++r.deadline_steps;
  }
  r.saturation_radius_median = medianOf(std::move(saturation));
  r.distance_to_distributions_median = medianOf(std::move(to_distributions));
  return r;
}

RunRow failedRunRow(const RunSpec& spec, const StudyConfig& c, std::optional<int> model_ns,
                    const std::string& error) {
  RunRow r = rowFrame(spec, c, model_ns);
  r.failed = true;
  r.error = error;
  return r;
}

json toJson(const RunRow& r, bool detail) {
  json initial = {{"ego", stateJson(r.ego_initial)}}, min_d = json::object(),
       first = json::object();
  for (size_t o = 0; o < r.obstacle_ids.size(); ++o) {
    if (o < r.obstacle_initial.size())
      initial[r.obstacle_ids[o]] = stateJson(r.obstacle_initial[o]);
    if (o < r.min_distance.size()) min_d[r.obstacle_ids[o]] = r.min_distance[o];
    if (o < r.first_violation_t.size())
      first[r.obstacle_ids[o]] = optionalJson(r.first_violation_t[o]);
  }
  json j = {{"key", r.key},
            {"scenario_label", r.scenario_label},
            {"scenario", r.scenario},
            {"setting", r.setting.name()},
            {"planner", toString(r.setting.planner)},
            {"epsilon", optionalJson(r.setting.epsilon)},
            {"n_s", r.n_s ? json(*r.n_s) : json(nullptr)},
            {"behavior", r.behavior},
            {"run", r.run},
            {"nominal", r.nominal()},
            {"ns_sweep", r.nsSweep()},
            {"seed", r.seed},
            {"d_safe_m2", r.d_safe},
            {"failed", r.failed},
            {"error", r.error},
            {"steps", r.steps},
            {"obstacles", r.obstacle_ids},
            {"initial_states", r.failed ? json(nullptr) : initial},
            {"min_distance_m", min_d},
            {"min_distance_any_m", optionalJson(r.min_distance_any)},
            {"first_violation_t_s", first},
            {"violation", r.violation},
            {"lane_change_t_s", optionalJson(r.lane_change_t)},
            {"solve_ms",
             {{"median", r.solve_ms_median}, {"p90", r.solve_ms_p90}, {"max", r.solve_ms_max}}},
            {"iterations_median", r.iterations_median},
            {"statuses", r.statuses},
            {"deadline_steps", r.deadline_steps},
            {"saturation_radius_median", optionalJson(r.saturation_radius_median)},
            {"distance_to_distributions_median", optionalJson(r.distance_to_distributions_median)}};
  if (detail) {
    json paths = json::array();
    for (const auto& p : r.obstacle_paths) paths.push_back(pathJson(p));
    j["detail"] = {{"solve_ms_steps", r.solve_ms_steps},
                   {"iterations_steps", r.iterations_steps},
                   {"ego_path", pathJson(r.ego_path)},
                   {"obstacle_paths", paths}};
  }
  return j;
}

RunRow runRowFromJson(const json& j, const RunSpec& spec) {
  const std::string f = "row";
  requireObject(j, f);
  RunRow r;
  auto str = [&](const char* key, std::string& v) {
    if (!j.contains(key)) throw FieldError(join(f, key), "is missing");
    v = string(j[key], join(f, key));
  };
  str("key", r.key);
  if (r.key != spec.key)
    throw FieldError("row.key", "is '" + r.key + "', not the run '" + spec.key + "'");
  r.setting = spec.setting;
  str("scenario_label", r.scenario_label);
  str("scenario", r.scenario);
  str("behavior", r.behavior);
  str("error", r.error);
  if (j.contains("n_s") && !j["n_s"].is_null())
    r.n_s = static_cast<int>(integer(j["n_s"], "row.n_s", 1, 1000000));
  r.run = static_cast<int>(integer(j.at("run"), "row.run", kNominalRun, 100000000));
  if (!j.contains("seed") || !j["seed"].is_number_unsigned())
    throw FieldError("row.seed", "must be a whole number >= 0");
  r.seed = j["seed"].get<std::uint64_t>();
  r.d_safe = number(j, "d_safe_m2", f);
  optionalBool(j, "failed", f, r.failed);
  optionalBool(j, "violation", f, r.violation);
  r.steps = static_cast<int>(integer(j.at("steps"), "row.steps", 0, 100000000));
  if (!j.contains("obstacles") || !j["obstacles"].is_array())
    throw FieldError("row.obstacles", "must be an array of ids");
  for (const json& id : j["obstacles"]) r.obstacle_ids.push_back(string(id, "row.obstacles"));
  if (!r.failed) {
    const json& init = j.at("initial_states");
    r.ego_initial = stateFrom(init.at("ego"), "row.initial_states.ego");
    for (const std::string& id : r.obstacle_ids) {
      const std::string g = "row.initial_states." + id;
      if (!init.contains(id)) throw FieldError(g, "is missing");
      r.obstacle_initial.push_back(stateFrom(init[id], g));
      r.min_distance.push_back(number(j.at("min_distance_m"), id.c_str(), "row.min_distance_m"));
      r.first_violation_t.push_back(
          optionalFrom(j.at("first_violation_t_s"), id.c_str(), "row.first_violation_t_s"));
    }
  }
  r.min_distance_any = optionalFrom(j, "min_distance_any_m", f);
  r.lane_change_t = optionalFrom(j, "lane_change_t_s", f);
  const json& ms = j.at("solve_ms");
  r.solve_ms_median = number(ms, "median", "row.solve_ms");
  r.solve_ms_p90 = number(ms, "p90", "row.solve_ms");
  r.solve_ms_max = number(ms, "max", "row.solve_ms");
  r.iterations_median = number(j, "iterations_median", f);
  for (auto it = j.at("statuses").begin(); it != j["statuses"].end(); ++it)
    r.statuses[it.key()] = static_cast<int>(integer(*it, "row.statuses." + it.key(), 0, 100000000));
  r.deadline_steps =
      static_cast<int>(integer(j.at("deadline_steps"), "row.deadline_steps", 0, 100000000));
  r.saturation_radius_median = optionalFrom(j, "saturation_radius_median", f);
  r.distance_to_distributions_median = optionalFrom(j, "distance_to_distributions_median", f);
  if (auto d = j.find("detail"); d != j.end()) {
    for (const json& v : d->at("solve_ms_steps"))
      r.solve_ms_steps.push_back(toNumber(v, "row.detail.solve_ms_steps"));
    for (const json& v : d->at("iterations_steps"))
      r.iterations_steps.push_back(
          static_cast<int>(integer(v, "row.detail.iterations_steps", 0, 100000000)));
    r.ego_path = pathFrom(d->at("ego_path"), "row.detail.ego_path");
    const json& paths = d->at("obstacle_paths");
    for (size_t o = 0; o < paths.size(); ++o)
      r.obstacle_paths.push_back(
          pathFrom(paths[o], "row.detail.obstacle_paths[" + std::to_string(o) + "]"));
  }
  return r;
}

}  // namespace drcmpc
