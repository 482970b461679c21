#include "io/plan_json.h"

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "core/planner/request_validation.h"
#include "io/json_read.h"

namespace drcmpc {
namespace {

using nlohmann::json;

using json_read::number;  // number(obj, key, prefix): finite, or FieldError "prefix.key"

std::optional<double> optionalNumber(const json& obj, const std::string& key) {
  auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return std::nullopt;
  if (!it->is_number()) throw FieldError(key, "must be a number");
  return it->get<double>();
}

const json& object(const json& obj, const std::string& key, const std::string& field) {
  auto it = obj.find(key);
  if (it == obj.end()) throw FieldError(field, "is missing");
  if (!it->is_object()) throw FieldError(field, "must be an object");
  return *it;
}

// Unknown fields are refused at every level, naming their path ("obstacles[0].vx"): a typo
// must not silently become a default. An obstacle's state sits beside its "id" and "class".
State stateFrom(const json& j, const std::string& field, bool of_obstacle = false) {
  if (of_obstacle)
    json_read::rejectUnknown(j, {"id", "class", "px", "py", "theta", "v"}, field);
  else
    json_read::rejectUnknown(j, {"px", "py", "theta", "v"}, field);
  return {number(j, "px", field), number(j, "py", field), number(j, "theta", field),
          number(j, "v", field)};
}

std::string text(const json& obj, const std::string& key, const std::string& field) {
  auto it = obj.find(key);
  if (it == obj.end()) throw FieldError(field, "is missing");
  if (!it->is_string()) throw FieldError(field, "must be a string");
  return it->get<std::string>();
}

// An array of `n` finite numbers (n = 0: any length).
Eigen::VectorXd numbers(const json& j, const std::string& field, Eigen::Index n) {
  if (!j.is_array() || (n > 0 && static_cast<Eigen::Index>(j.size()) != n))
    throw FieldError(field, n > 0 ? "must be an array of " + std::to_string(n) + " numbers"
                                  : std::string("must be an array of numbers"));
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (size_t k = 0; k < j.size(); ++k) {
    const std::string f = field + "[" + std::to_string(k) + "]";
    if (!j[k].is_number()) throw FieldError(f, "must be a number");
    v[static_cast<Eigen::Index>(k)] = j[k].get<double>();
  }
  return v;
}

const json& array(const json& obj, const std::string& key, const std::string& field) {
  auto it = obj.find(key);
  if (it == obj.end()) throw FieldError(field, "is missing");
  if (!it->is_array()) throw FieldError(field, "must be an array");
  return *it;
}

// JSON has no NaN or infinity; toJson writes them as null. A null reads back as `null_value`.
double numberOrNull(const json& obj, const std::string& key, double null_value) {
  const json& v = obj.at(key);
  if (v.is_null()) return null_value;
  if (!v.is_number()) throw FieldError(key, "must be a number or null");
  return v.get<double>();
}

// Per obstacle and step. Null entries: -inf for risk (a vacuous bound), NaN otherwise.
std::vector<std::vector<double>> matrix(const json& j, const std::string& field,
                                        bool null_is_minus_inf) {
  if (!j.is_array()) throw FieldError(field, "must be an array of arrays");
  std::vector<std::vector<double>> out;
  for (size_t o = 0; o < j.size(); ++o) {
    const std::string fo = field + "[" + std::to_string(o) + "]";
    if (!j[o].is_array()) throw FieldError(fo, "must be an array");
    std::vector<double> row;
    for (size_t k = 0; k < j[o].size(); ++k) {
      const json& v = j[o][k];
      if (v.is_null())
        row.push_back(null_is_minus_inf ? -std::numeric_limits<double>::infinity()
                                        : std::numeric_limits<double>::quiet_NaN());
      else if (v.is_number())
        row.push_back(v.get<double>());
      else
        throw FieldError(fo + "[" + std::to_string(k) + "]", "must be a number");
    }
    out.push_back(std::move(row));
  }
  return out;
}

json vec(const Eigen::Ref<const Eigen::VectorXd>& v) {
  json a = json::array();
  for (Eigen::Index k = 0; k < v.size(); ++k) a.push_back(v[k]);
  return a;
}

json points(const std::vector<Eigen::Vector2d>& ps) {
  json a = json::array();
  for (const Eigen::Vector2d& p : ps) a.push_back(vec(p));
  return a;
}

std::vector<Eigen::Vector2d> pointsFrom(const json& obj, const std::string& key,
                                        const std::string& field) {
  const json& a = array(obj, key, field);
  std::vector<Eigen::Vector2d> out;
  out.reserve(a.size());
  for (size_t k = 0; k < a.size(); ++k)
    out.emplace_back(numbers(a[k], field + "[" + std::to_string(k) + "]", 2));
  return out;
}

// obstacles[k].support[i-1] (docs/dashboard.md): {samples, weights, box (absent without one),
// cells}.
json toJson(const StepSupport& s) {
  json weights = json::array();
  for (double w : s.weights) weights.push_back(w);
  json j = {{"samples", points(s.samples)}, {"weights", weights}, {"cells", points(s.cells)}};
  if (s.has_box) j["box"] = {vec(s.box_lo), vec(s.box_hi)};
  return j;
}

StepSupport stepSupportFrom(const json& j, const std::string& field) {
  if (!j.is_object()) throw FieldError(field, "must be an object");
  StepSupport s;
  s.samples = pointsFrom(j, "samples", field + ".samples");
  const Eigen::VectorXd w = numbers(array(j, "weights", field + ".weights"), field + ".weights", 0);
  s.weights.assign(w.data(), w.data() + w.size());
  if (auto box = j.find("box"); box != j.end() && !box->is_null()) {
    if (!box->is_array() || box->size() != 2)
      throw FieldError(field + ".box", "must be [[xmin, ymin], [xmax, ymax]]");
    s.has_box = true;
    s.box_lo = numbers((*box)[0], field + ".box[0]", 2);
    s.box_hi = numbers((*box)[1], field + ".box[1]", 2);
  }
  if (j.contains("cells")) s.cells = pointsFrom(j, "cells", field + ".cells");
  return s;
}

}  // namespace

PlanRequest planRequestFromJson(const json& j) {
  if (!j.is_object()) throw FieldError("request", "must be a JSON object");
  static const std::set<std::string> known = {
      "request_id", "planner", "ego",   "u_prev",    "obstacles", "v_ref", "epsilon",
      "alpha",      "d_safe",  "model", "client_id", "y_ref",     "goal",  "report_support"};
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!known.count(it.key()))  // an empty key still needs a name to be reported by
      throw FieldError(it.key().empty() ? "\"\"" : it.key(), "is not a known request field");
  PlanRequest r;
  if (auto it = j.find("request_id"); it != j.end()) {
    if (!it->is_string()) throw FieldError("request_id", "must be a string");
    r.request_id = it->get<std::string>();
  }
  if (auto it = j.find("planner"); it != j.end()) {
    if (!it->is_string()) throw FieldError("planner", "must be a string");
    r.planner = it->get<std::string>();
  }
  r.ego = stateFrom(object(j, "ego", "ego"), "ego");
  if (j.contains("u_prev")) {
    const json& u = object(j, "u_prev", "u_prev");
    json_read::rejectUnknown(u, {"a", "delta"}, "u_prev");
    r.u_prev = {number(u, "a", "u_prev"), number(u, "delta", "u_prev")};
  }
  if (auto it = j.find("obstacles"); it != j.end()) {
    if (!it->is_array()) throw FieldError("obstacles", "must be an array");
    for (size_t o = 0; o < it->size(); ++o) {
      const std::string f = "obstacles[" + std::to_string(o) + "]";
      const json& ob = (*it)[o];
      if (!ob.is_object()) throw FieldError(f, "must be an object");
      ObstacleObservation obs;
      auto id = ob.find("id");
      if (id == ob.end()) throw FieldError(f + ".id", "is missing (every obstacle needs an id)");
      if (id->is_string())
        obs.id = id->get<std::string>();
      else if (id->is_number_integer())
        obs.id = std::to_string(id->get<long long>());
      else
        throw FieldError(f + ".id", "must be a string or an integer");
      if (auto c = ob.find("class"); c != ob.end()) {
        // Which classes exist is the planner configuration's (the planner checks the name);
        // here only that it is a name.
        if (!c->is_string()) throw FieldError(f + ".class", "must be a string");
        obs.obstacle_class = c->get<std::string>();
        if (obs.obstacle_class.size() > RequestLimits::kMaxObstacleIdLength)
          throw FieldError(f + ".class", "is longer than " +
                                             std::to_string(RequestLimits::kMaxObstacleIdLength) +
                                             " characters");
      }
      obs.state = stateFrom(ob, f, true);
      r.obstacles.push_back(obs);
    }
  }
  r.v_ref = optionalNumber(j, "v_ref");
  r.y_ref = optionalNumber(j, "y_ref");
  if (auto it = j.find("goal"); it != j.end() && !it->is_null()) {
    const json& g = object(j, "goal", "goal");
    json_read::rejectUnknown(g, {"px", "py"}, "goal");
    r.goal = Eigen::Vector2d(number(g, "px", "goal"), number(g, "py", "goal"));
  }
  r.alpha = optionalNumber(j, "alpha");
  r.d_safe = optionalNumber(j, "d_safe");
  if (auto it = j.find("epsilon"); it != j.end() && !it->is_null()) {
    if (it->is_string()) {
      if (it->get<std::string>() != "model")
        throw FieldError("epsilon", "must be a number or the string \"model\"");
      r.epsilon_from_model = true;
    } else if (it->is_number()) {
      r.epsilon = it->get<double>();
    } else {
      throw FieldError("epsilon", "must be a number or the string \"model\"");
    }
  }
  json_read::optionalBool(j, "report_support", "", r.report_support);
  return r;
}

json toJson(const PlanRequest& r) {
  json obs = json::array();
  for (const auto& o : r.obstacles) {
    obs.push_back({{"id", o.id},
                   {"px", o.state[kPx]},
                   {"py", o.state[kPy]},
                   {"theta", o.state[kTheta]},
                   {"v", o.state[kV]}});
    if (!o.obstacle_class.empty()) obs.back()["class"] = o.obstacle_class;
  }
  json j = {
      {"request_id", r.request_id},
      {"planner", r.planner},
      {"ego", {{"px", r.ego[kPx]}, {"py", r.ego[kPy]}, {"theta", r.ego[kTheta]}, {"v", r.ego[kV]}}},
      {"u_prev", {{"a", r.u_prev[kAccel]}, {"delta", r.u_prev[kSteer]}}},
      {"obstacles", obs}};
  if (r.v_ref) j["v_ref"] = *r.v_ref;
  if (r.y_ref) j["y_ref"] = *r.y_ref;
  if (r.goal) j["goal"] = {{"px", (*r.goal)[0]}, {"py", (*r.goal)[1]}};
  if (r.epsilon_from_model)
    j["epsilon"] = "model";
  else if (r.epsilon)
    j["epsilon"] = *r.epsilon;
  if (r.alpha) j["alpha"] = *r.alpha;
  if (r.d_safe) j["d_safe"] = *r.d_safe;
  if (r.report_support) j["report_support"] = true;
  return j;
}

json toJson(const PlanResponse& r) {
  json controls = json::array(), states = json::array(), obstacles = json::array();
  for (const Control& u : r.controls) controls.push_back(vec(u));
  for (const State& x : r.states) states.push_back(vec(x));
  for (const ObstaclePrediction& o : r.obstacles) {
    obstacles.push_back(
        {{"id", o.id}, {"predictor", o.predictor}, {"predicted", points(o.predicted)}});
    if (!o.support.empty()) {
      json support = json::array();
      for (const StepSupport& s : o.support) support.push_back(toJson(s));
      obstacles.back()["support"] = std::move(support);
    }
  }
  json attempts = json::array();
  for (const PlanAttempt& a : r.attempts)
    attempts.push_back({{"kind", a.kind},
                        {"status", a.status},
                        {"iterations", a.iterations},
                        {"ms", a.ms},
                        {"evaluation_errors", a.evaluation_errors}});
  json j = {
      {"request_id", r.request_id},
      {"status", toString(r.status)},
      {"message", r.message},
      {"planner", r.planner},
      {"model", r.model_name.empty() ? json(nullptr)
                                     : json{{"name", r.model_name}, {"version", r.model_version}}},
      {"controls", controls},
      {"states", states},
      {"obstacles", obstacles},
      {"risk", r.risk},  // -inf (vacuous bound) is written as null
      {"iterations", r.iterations},
      {"solve_ms", r.solve_ms},
      {"cost", r.cost},
      {"solver_status", r.solver_status},
      {"warm_started", r.warm_started},
      {"attempts", attempts}};
  if (!r.field.empty()) j["field"] = r.field;
  // Beside the message: why a fallback braked, as one of a fixed set of names (null otherwise).
  j["fallback_cause"] =
      r.fallback_cause == FallbackCause::None ? json(nullptr) : json(toString(r.fallback_cause));
  if (!r.epsilon.empty()) j["epsilon"] = r.epsilon;
  if (!r.epsilon_effective.empty()) j["epsilon_effective"] = r.epsilon_effective;
  if (!r.dr_support.empty()) j["dr_support"] = r.dr_support;
  if (!r.dr_support_margin.empty()) j["dr_support_margin"] = r.dr_support_margin;
  if (!r.saturation_radius.empty()) j["saturation_radius"] = r.saturation_radius;
  if (!r.distance_to_distributions.empty())
    j["distance_to_distributions"] = r.distance_to_distributions;
  if (!r.dr_centre.empty()) {
    j["dr_centre"] = r.dr_centre;
    j["dr_kernel_length"] = r.dr_kernel_length;
  }
  if (r.status == PlanStatus::SolvedSoft) j["max_slack"] = r.max_slack;
  return j;
}

PlanResponse planResponseFromJson(const json& j) {
  if (!j.is_object()) throw FieldError("response", "must be a JSON object");
  PlanResponse r;
  r.request_id = text(j, "request_id", "request_id");
  const std::string status = text(j, "status", "status");
  bool known = false;
  for (PlanStatus p :
       {PlanStatus::Solved, PlanStatus::SolvedSoft, PlanStatus::Fallback, PlanStatus::Invalid})
    if (status == toString(p)) {
      r.status = p;
      known = true;
    }
  if (!known) throw FieldError("status", "'" + status + "' is not a plan status");
  if (j.contains("message")) r.message = text(j, "message", "message");
  if (j.contains("field")) r.field = text(j, "field", "field");
  if (auto it = j.find("fallback_cause"); it != j.end() && !it->is_null()) {
    FallbackCause cause = FallbackCause::None;
    try {
      cause = fallbackCauseFromName(text(j, "fallback_cause", "fallback_cause"));
    } catch (const std::invalid_argument&) {
    }
    if (cause == FallbackCause::None)
      throw FieldError("fallback_cause",
                       "must be null or one of not_converged, check_rejected, internal_error, "
                       "worker_lost, deadline");
    r.fallback_cause = cause;
  }
  if (j.contains("planner")) r.planner = text(j, "planner", "planner");
  if (auto m = j.find("model"); m != j.end() && !m->is_null()) {
    if (!m->is_object()) throw FieldError("model", "must be an object or null");
    r.model_name = text(*m, "name", "model.name");
    auto v = m->find("version");
    if (v == m->end() || !v->is_number_integer())
      throw FieldError("model.version", "must be an integer");
    r.model_version = v->get<int>();
  }
  if (j.contains("controls")) {
    const json& a = array(j, "controls", "controls");
    for (size_t k = 0; k < a.size(); ++k)
      r.controls.push_back(numbers(a[k], "controls[" + std::to_string(k) + "]", 2));
  }
  if (j.contains("states")) {
    const json& a = array(j, "states", "states");
    for (size_t k = 0; k < a.size(); ++k)
      r.states.push_back(numbers(a[k], "states[" + std::to_string(k) + "]", 4));
  }
  if (j.contains("obstacles")) {
    const json& a = array(j, "obstacles", "obstacles");
    for (size_t o = 0; o < a.size(); ++o) {
      const std::string f = "obstacles[" + std::to_string(o) + "]";
      if (!a[o].is_object()) throw FieldError(f, "must be an object");
      ObstaclePrediction p;
      p.id = text(a[o], "id", f + ".id");
      p.predictor = text(a[o], "predictor", f + ".predictor");
      const json& pts = array(a[o], "predicted", f + ".predicted");
      for (size_t k = 0; k < pts.size(); ++k)
        p.predicted.push_back(numbers(pts[k], f + ".predicted[" + std::to_string(k) + "]", 2));
      if (a[o].contains("support")) {
        const json& steps = array(a[o], "support", f + ".support");
        for (size_t k = 0; k < steps.size(); ++k)
          p.support.push_back(stepSupportFrom(steps[k], f + ".support[" + std::to_string(k) + "]"));
      }
      r.obstacles.push_back(std::move(p));
    }
  }
  if (auto it = j.find("risk"); it != j.end()) r.risk = matrix(*it, "risk", true);
  if (auto it = j.find("epsilon"); it != j.end()) {
    const Eigen::VectorXd e = numbers(*it, "epsilon", 0);
    r.epsilon.assign(e.data(), e.data() + e.size());
  }
  if (auto it = j.find("epsilon_effective"); it != j.end())
    r.epsilon_effective = matrix(*it, "epsilon_effective", false);
  if (auto it = j.find("dr_support"); it != j.end()) {
    if (!it->is_string() || (*it != "samples" && *it != "reachable"))
      throw FieldError("dr_support", "must be \"samples\" or \"reachable\"");
    r.dr_support = it->get<std::string>();
  }
  if (auto it = j.find("dr_support_margin"); it != j.end())
    r.dr_support_margin = matrix(*it, "dr_support_margin", false);
  if (auto it = j.find("saturation_radius"); it != j.end())
    r.saturation_radius = matrix(*it, "saturation_radius", false);
  if (auto it = j.find("distance_to_distributions"); it != j.end())
    r.distance_to_distributions = matrix(*it, "distance_to_distributions", false);
  if (j.contains("dr_centre")) r.dr_centre = text(j, "dr_centre", "dr_centre");
  if (auto it = j.find("dr_kernel_length"); it != j.end())
    r.dr_kernel_length = json_read::toNumber(*it, "dr_kernel_length");
  if (auto it = j.find("iterations"); it != j.end()) {
    if (!it->is_number_integer()) throw FieldError("iterations", "must be an integer");
    r.iterations = it->get<int>();
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (j.contains("solve_ms")) r.solve_ms = numberOrNull(j, "solve_ms", nan);
  if (j.contains("cost")) r.cost = numberOrNull(j, "cost", nan);
  if (j.contains("max_slack")) r.max_slack = numberOrNull(j, "max_slack", nan);
  if (j.contains("solver_status")) r.solver_status = text(j, "solver_status", "solver_status");
  if (auto it = j.find("warm_started"); it != j.end()) {
    if (!it->is_boolean()) throw FieldError("warm_started", "must be true or false");
    r.warm_started = it->get<bool>();
  }
  if (j.contains("attempts")) {
    const json& a = array(j, "attempts", "attempts");
    for (size_t k = 0; k < a.size(); ++k) {
      const std::string f = "attempts[" + std::to_string(k) + "]";
      if (!a[k].is_object()) throw FieldError(f, "must be an object");
      PlanAttempt at;
      at.kind = text(a[k], "kind", f + ".kind");
      at.status = text(a[k], "status", f + ".status");
      auto it = a[k].find("iterations");
      if (it == a[k].end() || !it->is_number_integer())
        throw FieldError(f + ".iterations", "must be an integer");
      at.iterations = it->get<int>();
      auto ms = a[k].find("ms");
      if (ms == a[k].end() || !(ms->is_number() || ms->is_null()))
        throw FieldError(f + ".ms", "must be a number");
      at.ms = ms->is_null() ? nan : ms->get<double>();
      if (auto e = a[k].find("evaluation_errors"); e != a[k].end())
        at.evaluation_errors = static_cast<int>(
            json_read::integer(*e, f + ".evaluation_errors", 0, std::numeric_limits<int>::max()));
      r.attempts.push_back(std::move(at));
    }
  }
  return r;
}

}  // namespace drcmpc
