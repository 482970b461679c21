#include "io/planner_config_json.h"
#include "io/json_read.h"

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>

namespace drcmpc {
namespace {

using nlohmann::json;

void rejectUnknown(const json& j, const std::set<std::string>& known, const std::string& prefix) {
  if (!j.is_object()) throw FieldError(prefix.empty() ? "config" : prefix, "must be an object");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!known.count(it.key()))
      throw FieldError(prefix + it.key(), "is not a known configuration field");
}

// One of an enumeration's values by its name (toString), naming every allowed one otherwise.
template <typename Enum>
void readChoice(const json& j, const char* key, std::initializer_list<Enum> values, Enum& out) {
  auto it = j.find(key);
  if (it == j.end()) return;
  std::string names;
  for (Enum v : values) {
    if (it->is_string() && it->get<std::string>() == toString(v)) {
      out = v;
      return;
    }
    names += std::string(names.empty() ? "" : ", ") + "\"" + toString(v) + "\"";
  }
  throw FieldError(key, "must be one of " + names);
}

void read(const json& j, const char* key, const std::string& prefix, double& v, double lo,
          double hi) {
  auto it = j.find(key);
  if (it == j.end()) return;
  if (!it->is_number()) throw FieldError(prefix + key, "must be a number");
  const double x = it->get<double>();
  if (!std::isfinite(x) || x < lo || x > hi)
    throw FieldError(prefix + key,
                     "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  v = x;
}

void read(const json& j, const char* key, const std::string& prefix, int& v, int lo, int hi) {
  auto it = j.find(key);
  if (it == j.end()) return;
  if (!it->is_number_integer()) throw FieldError(prefix + key, "must be an integer");
  const long long x = it->get<long long>();
  if (x < lo || x > hi)
    throw FieldError(prefix + key,
                     "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  v = static_cast<int>(x);
}

template <int n>
void readVec(const json& j, const char* key, const std::string& prefix,
             Eigen::Matrix<double, n, 1>& v) {
  auto it = j.find(key);
  if (it == j.end()) return;
  if (!it->is_array() || it->size() != n)
    throw FieldError(prefix + key, "must be an array of " + std::to_string(n) + " numbers");
  for (int k = 0; k < n; ++k) {
    if (!(*it)[k].is_number() || !((*it)[k].get<double>() >= 0.0))
      throw FieldError(prefix + key, "entries must be numbers >= 0");
    v[k] = (*it)[k].get<double>();
  }
}

}  // namespace

PlannerConfig plannerConfigFromJson(const json& j) {
  PlannerConfig c;
  rejectUnknown(j,
                {"horizon",
                 "wheelbase",
                 "dt",
                 "v_ref",
                 "y_ref",
                 "d_safe",
                 "alpha",
                 "epsilon",
                 "max_obstacles",
                 "soft_penalty",
                 "warm_start_radius",
                 "dr_warm_start",
                 "dr_formulation",
                 "dr_smoothing_gap",
                 "weights",
                 "solver",
                 "features",
                 "dr_radius_reaches_distributions",
                 "dr_certificate_regularization",
                 "dr_mu_strategy",
                 "dr_max_iterations",
                 "dr_support",
                 "dr_support_grid",
                 "obstacle_limits",
                 "default_obstacle_class",
                 "dr_centre",
                 "comment"},
                "");
  read(j, "horizon", "", c.horizon, 1, 50);
  read(j, "wheelbase", "", c.model.wheelbase, 1e-3, 100.0);
  read(j, "dt", "", c.model.dt, 1e-4, 10.0);
  read(j, "v_ref", "", c.v_ref, 0.0, c.state_bounds.hi[kV]);
  read(j, "y_ref", "", c.y_ref, c.state_bounds.lo[kPy], c.state_bounds.hi[kPy]);
  read(j, "d_safe", "", c.d_safe, 1e-9, 1e6);
  read(j, "alpha", "", c.alpha, 1e-9, 1.0 - 1e-9);
  read(j, "epsilon", "", c.epsilon, 0.0, 1e6);
  read(j, "max_obstacles", "", c.max_obstacles, 0, 256);
  read(j, "soft_penalty", "", c.soft_penalty, 1e-9, 1e12);
  read(j, "warm_start_radius", "", c.warm_start_radius, 0.0, 1e9);
  readChoice(j, "dr_warm_start", {DrWarmStart::Cold, DrWarmStart::Primal, DrWarmStart::PrimalDual},
             c.dr_warm_start);
  readChoice(j, "dr_formulation", {DrFormulation::Lifted, DrFormulation::Condensed},
             c.dr_formulation);
  read(j, "dr_smoothing_gap", "", c.dr_smoothing_gap, 1e-12, 1.0);
  if (auto b = j.find("dr_radius_reaches_distributions"); b != j.end()) {
    if (!b->is_boolean())
      throw FieldError("dr_radius_reaches_distributions", "must be true or false");
    c.dr_radius_reaches_distributions = b->get<bool>();
  }
  read(j, "dr_certificate_regularization", "", c.dr_certificate_regularization, 0.0, 1e6);
  read(j, "dr_max_iterations", "", c.dr_max_iterations, 1, 100000);
  if (auto m = j.find("dr_mu_strategy"); m != j.end()) {
    if (!m->is_string() ||
        (m->get<std::string>() != "monotone" && m->get<std::string>() != "adaptive"))
      throw FieldError("dr_mu_strategy", "must be \"monotone\" or \"adaptive\"");
    c.dr_mu_strategy = m->get<std::string>();
  }
  readChoice(j, "dr_support", {DrSupport::Samples, DrSupport::Reachable}, c.dr_support);
  if (auto g = j.find("dr_support_grid"); g != j.end()) {
    rejectUnknown(*g, {"spacing", "window", "cell_losses", "margin"}, "dr_support_grid.");
    for (const char* key : {"cell_losses", "margin"})
      if (auto b = g->find(key); b != g->end()) {
        if (!b->is_boolean())
          throw FieldError(std::string("dr_support_grid.") + key, "must be true or false");
        (std::string(key) == "margin" ? c.dr_support_grid.margin : c.dr_support_grid.cell_losses) =
            b->get<bool>();
      }
    read(*g, "spacing", "dr_support_grid.", c.dr_support_grid.spacing, 1e-3, 100.0);
    read(*g, "window", "dr_support_grid.", c.dr_support_grid.window, 0.0, 100.0);
  }
  if (auto o = j.find("obstacle_limits"); o != j.end()) {
    // The declared obstacle classes: each named object changes the limits of that class (a new
    // name declares a class, starting from the "vehicle" defaults).
    if (!o->is_object()) throw FieldError("obstacle_limits", "must be an object of classes");
    for (auto v = o->begin(); v != o->end(); ++v) {
      const std::string p = "obstacle_limits." + v.key() + ".";
      if (v.key().empty() || v.key().size() > 64)
        throw FieldError("obstacle_limits", "a class name must have 1 to 64 characters");
      if (!v->is_object()) throw FieldError(p.substr(0, p.size() - 1), "must be an object");
      ObstacleLimits& l = c.obstacle_classes[v.key()];
      rejectUnknown(*v,
                    {"v_min", "v_max", "a_min", "a_max", "steer_max", "wheelbase", "theta_min",
                     "theta_max", "y_min", "y_max"},
                    p);
      read(*v, "v_min", p, l.v_min, 0.0, 1e3);
      read(*v, "v_max", p, l.v_max, 0.0, 1e3);
      read(*v, "a_min", p, l.a_min, -1e3, 0.0);
      read(*v, "a_max", p, l.a_max, 0.0, 1e3);
      read(*v, "steer_max", p, l.steer_max, 0.0, 1.5);
      read(*v, "wheelbase", p, l.wheelbase, 1e-3, 100.0);
      read(*v, "theta_min", p, l.theta_min, -100.0, 100.0);
      read(*v, "theta_max", p, l.theta_max, -100.0, 100.0);
      read(*v, "y_min", p, l.y_min, -1e6, 1e6);
      read(*v, "y_max", p, l.y_max, -1e6, 1e6);
      if (const std::string e = l.validate(); !e.empty())
        throw FieldError(p + e.substr(0, e.find(':')), e.substr(e.find(':') + 2));
    }
  }
  if (auto d = j.find("default_obstacle_class"); d != j.end()) {
    if (!d->is_string()) throw FieldError("default_obstacle_class", "must be a string");
    c.default_obstacle_class = d->get<std::string>();
  }
  if (!c.obstacle_classes.count(c.default_obstacle_class))
    throw FieldError("default_obstacle_class",
                     "\"" + c.default_obstacle_class + "\" is not a class of obstacle_limits");
  readChoice(j, "dr_centre", {DrCentre::Distribution, DrCentre::Embedding}, c.dr_centre);
  if (auto w = j.find("weights"); w != j.end()) {
    rejectUnknown(*w, {"R1", "R2", "Q_stage", "Q_terminal"}, "weights.");
    readVec<2>(*w, "R1", "weights.", c.weights.R1);
    readVec<2>(*w, "R2", "weights.", c.weights.R2);
    readVec<4>(*w, "Q_stage", "weights.", c.weights.Q_stage);
    readVec<4>(*w, "Q_terminal", "weights.", c.weights.Q_terminal);
  }
  if (auto f = j.find("features"); f != j.end()) {
    rejectUnknown(*f, {"rel_tol", "max_rank"}, "features.");
    read(*f, "rel_tol", "features.", c.features.rel_tol, 0.0, 1.0);
    read(*f, "max_rank", "features.", c.features.max_rank, 1, 1024);
  }
  if (auto s = j.find("solver"); s != j.end()) {
    const std::string p = "solver.";
    rejectUnknown(*s,
                  {"tolerance", "constraint_tolerance", "acceptable_tolerance", "max_iterations",
                   "max_cpu_time", "mu_strategy", "mu_init_warm", "warm_start_bound_push",
                   "mumps_mem_percent", "mumps_pivtol", "print_level", "warm_start"},
                  p);
    SolverOptions& o = c.solver;
    read(*s, "tolerance", p, o.tolerance, 1e-14, 1.0);
    read(*s, "constraint_tolerance", p, o.constraint_tolerance, 1e-14, 1.0);
    read(*s, "acceptable_tolerance", p, o.acceptable_tolerance, 1e-14, 1.0);
    read(*s, "max_iterations", p, o.max_iterations, 1, 100000);
    read(*s, "max_cpu_time", p, o.max_cpu_time, 1e-6, 3600.0);
    read(*s, "mu_init_warm", p, o.mu_init_warm, 1e-14, 1.0);
    read(*s, "warm_start_bound_push", p, o.warm_start_bound_push, 1e-14, 1.0);
    read(*s, "mumps_mem_percent", p, o.mumps_mem_percent, 0, 100000);
    read(*s, "mumps_pivtol", p, o.mumps_pivtol, 0.0, 1.0);
    read(*s, "print_level", p, o.print_level, 0, 12);
    if (auto m = s->find("mu_strategy"); m != s->end()) {
      if (!m->is_string()) throw FieldError(p + "mu_strategy", "must be a string");
      o.mu_strategy = m->get<std::string>();
    }
    if (auto w = s->find("warm_start"); w != s->end()) {
      if (!w->is_boolean()) throw FieldError(p + "warm_start", "must be true or false");
      o.warm_start = w->get<bool>();
    }
    std::string err;
    if (!o.isValid(&err))
      throw FieldError(p + err.substr(0, err.find(':')), err.substr(err.find(':') + 2));
  }
  return c;
}

PlannerConfig loadPlannerConfigFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FieldError("config", "cannot open '" + path + "'");
  try {
    std::stringstream text;
    text << in.rdbuf();
    return plannerConfigFromJson(json_read::parseStrict(text.str()));
  } catch (const json::parse_error& e) {
    throw FieldError("config", "'" + path + "' is not valid JSON: " + e.what());
  }
}

}  // namespace drcmpc
