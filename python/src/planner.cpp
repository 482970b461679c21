#include "python/src/planner.h"

#include <pybind11/stl.h>

#include <chrono>

#include "io/plan_json.h"
#include "io/planner_config_json.h"
#include "python/src/convert.h"
#include "python/src/errors.h"
#include "python/src/model.h"
#include "python/src/response.h"
#include "python/src/solve_lock.h"

namespace drcmpc::python {

namespace {

using nlohmann::json;

// A state given as a dict is passed on as it is (the reader checks its keys); as 4 numbers it
// becomes {px, py, theta, v}.
json stateJson(const py::handle& v, const std::string& field) {
  json j = toJsonValue(v, field);
  if (j.is_object()) return j;
  if (!j.is_array() || j.size() != 4)
    throw FieldError(field, "must be a dict {px, py, theta, v} or 4 numbers [px, py, theta, v]");
  return {{"px", j[0]}, {"py", j[1]}, {"theta", j[2]}, {"v", j[3]}};
}

json pairJson(const py::handle& v, const std::string& field, const char* a, const char* b) {
  json j = toJsonValue(v, field);
  if (j.is_object()) return j;
  if (!j.is_array() || j.size() != 2)
    throw FieldError(field, std::string("must be a dict {") + a + ", " + b + "} or 2 numbers [" +
                                a + ", " + b + "]");
  return {{a, j[0]}, {b, j[1]}};
}

// Keyword arguments -> the request's JSON. ego (4,), u_prev (2,) and goal (2,) may be arrays;
// obstacles a (n, 4) array or a list of dicts and/or 4-number rows, rows taking their ids from
// obstacle_ids (default "obstacle-1", "obstacle-2", ...). Everything else as in the JSON API.
json requestFromKeywords(const py::kwargs& kw) {
  json j = json::object();
  std::vector<std::string> ids;
  if (kw.contains("obstacle_ids")) {
    const json given = toJsonValue(kw["obstacle_ids"], "obstacle_ids");
    if (!given.is_array()) throw FieldError("obstacle_ids", "must be a list of strings");
    for (size_t k = 0; k < given.size(); ++k) {
      if (!given[k].is_string())
        throw FieldError("obstacle_ids[" + std::to_string(k) + "]", "must be a string");
      ids.push_back(given[k].get<std::string>());
    }
  }
  for (auto item : kw) {
    const std::string key = item.first.cast<std::string>();
    if (key == "obstacle_ids") continue;
    if (key == "ego") {
      j[key] = stateJson(item.second, key);
    } else if (key == "u_prev") {
      j[key] = pairJson(item.second, key, "a", "delta");
    } else if (key == "goal") {
      j[key] = item.second.is_none() ? json(nullptr) : pairJson(item.second, key, "px", "py");
    } else if (key == "obstacles") {
      const json rows = toJsonValue(item.second, key);
      if (!rows.is_array()) throw FieldError(key, "must be a list or an (n, 4) array");
      json obstacles = json::array();
      for (size_t k = 0; k < rows.size(); ++k) {
        const std::string f = "obstacles[" + std::to_string(k) + "]";
        if (rows[k].is_object()) {
          obstacles.push_back(rows[k]);
          continue;
        }
        if (!rows[k].is_array() || rows[k].size() != 4)
          throw FieldError(f, "must be a dict {id, px, py, theta, v} or 4 numbers");
        json o = {{"px", rows[k][0]}, {"py", rows[k][1]}, {"theta", rows[k][2]}, {"v", rows[k][3]}};
        o["id"] = k < ids.size() ? ids[k] : "obstacle-" + std::to_string(k + 1);
        obstacles.push_back(std::move(o));
      }
      if (!ids.empty() && ids.size() != rows.size())
        throw FieldError("obstacle_ids", "has " + std::to_string(ids.size()) + " ids for " +
                                             std::to_string(rows.size()) + " obstacles");
      j[key] = std::move(obstacles);
    } else {
      j[key] = toJsonValue(item.second, key);
    }
  }
  return j;
}

PyPlanner makePyPlanner(const std::string& kind_name, const py::object& config,
                        const py::object& model) {
  PyPlanner p;
  try {
    p.kind = plannerKindFromName(kind_name);
  } catch (const std::invalid_argument& e) {
    raiseFieldError("kind", e.what());
  }
  p.config = configArgument(config);
  p.model = modelArgument(model);
  if (p.kind != PlannerKind::Nmpc && !p.model)
    raiseFieldError("model", std::string("planner '") + toString(p.kind) +
                                 "' needs a CKME model (a Model or a model file)");
  std::shared_ptr<const FittedCkme> fitted;
  {
    // Factorising the model's operators takes a while, and the solver is set up: both with the
    // GIL released and beside no other solve.
    SolveSection section;
    if (p.model) fitted = std::make_shared<const FittedCkme>(*p.model, p.config.features);
    p.planner = makePlanner(p.kind, p.config, fitted);
  }
  return p;
}

py::object plan(PyPlanner& p, const py::object& request, const py::kwargs& kw) {
  json j;
  if (!request.is_none()) {
    if (kw.size() > 0)
      throw py::type_error("plan() takes a request dict or keyword arguments, not both");
    j = toJsonValue(request, "");
  } else {
    j = requestFromKeywords(kw);
  }
  // The request names its planner in the JSON API; here the Planner object is the planner.
  const char* kind = toString(p.kind);
  if (j.is_object()) {
    auto it = j.find("planner");
    if (it == j.end() || it->is_null())
      j["planner"] = kind;
    else if (it->is_string() && *it != kind)
      raiseFieldError("planner", "this is a '" + std::string(kind) + "' Planner; the request " +
                                     "asks for '" + it->get<std::string>() + "'");
  }
  const PlanRequest req = planRequestFromJson(j);
  PlanResponse resp;
  double call_ms = 0.0;
  {
    SolveSection section;
    const auto t0 = std::chrono::steady_clock::now();
    resp = p.planner->plan(req);
    call_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  if (resp.status == PlanStatus::Invalid) raiseFieldErrorMessage(resp.field, resp.message);
  return wrapResponse(std::move(resp), call_ms);
}

}  // namespace

PyPlanner::~PyPlanner() {
  if (!planner) return;  // moved from
  if (inTrainingCallback()) {
    // Freed inside train()'s progress callback (its last reference dropped, or the garbage
    // collector): train() holds the lock for this thread's job and solves nothing meanwhile,
    // and a destructor cannot refuse.
    planner.reset();
  } else if (PyGILState_Check()) {
    SolveSection section;
    planner.reset();
  } else {
    std::lock_guard<std::mutex> lock(solveMutex());
    planner.reset();
  }
}

PlannerConfig configArgument(const py::handle& obj) {
  if (obj.is_none()) return PlannerConfig{};
  if (py::isinstance<Config>(obj)) return obj.cast<const Config&>().c;
  if (PyDict_Check(obj.ptr())) return plannerConfigFromJson(toJsonValue(obj, ""));
  return loadPlannerConfigFile(pathString(obj, "config"));
}

void bindPlanner(py::module_& m) {
  py::class_<Config>(m, "PlannerConfig", R"(A planner configuration (config/planner.json's schema).

PlannerConfig() holds the defaults; PlannerConfig.load(path) and PlannerConfig.from_dict(d)
read the file format, every field optional. Read-only.)")
      .def(py::init<>())
      .def_static(
          "load",
          [](const py::object& path) {
            return Config{loadPlannerConfigFile(pathString(path, "path"))};
          },
          py::arg("path"), "Reads a configuration file; FieldError names the bad field.")
      .def_static(
          "from_dict", [](const py::dict& d) { return Config{configArgument(d)}; },
          py::arg("config"), "The configuration of a dict in the file's schema.")
      .def_property_readonly(
          "horizon", [](const Config& s) { return s.c.horizon; }, "N")
      .def_property_readonly(
          "dt", [](const Config& s) { return s.c.model.dt; }, "Ts [s]")
      .def_property_readonly(
          "wheelbase", [](const Config& s) { return s.c.model.wheelbase; }, "[m]")
      .def_property_readonly(
          "v_ref", [](const Config& s) { return s.c.v_ref; }, "[m/s]")
      .def_property_readonly(
          "y_ref", [](const Config& s) { return s.c.y_ref; }, "[m]")
      .def_property_readonly(
          "d_safe", [](const Config& s) { return s.c.d_safe; }, "[m^2] squared safety distance")
      .def_property_readonly(
          "alpha", [](const Config& s) { return s.c.alpha; }, "CVaR level")
      .def_property_readonly(
          "epsilon", [](const Config& s) { return s.c.epsilon; }, "default MMD radius")
      .def_property_readonly("max_obstacles", [](const Config& s) { return s.c.max_obstacles; })
      .def_property_readonly("dr_formulation",
                             [](const Config& s) { return toString(s.c.dr_formulation); })
      .def_property_readonly("dr_support", [](const Config& s) { return toString(s.c.dr_support); })
      .def_property_readonly(
          "max_cpu_time", [](const Config& s) { return s.c.solver.max_cpu_time; },
          "[s] the per-solve deadline (wall clock)")
      .def("__repr__", [](const Config& s) {
        return "<drcmpc.PlannerConfig N=" + std::to_string(s.c.horizon) + ">";
      });

  py::class_<PyPlanner>(m, "Planner",
                        R"(One planner: 'nmpc', 'cmpc' or 'drcmpc' (docs/problem.md section 1).

Planner(kind, config=None, model=None): config is a PlannerConfig, a dict or a file path
(None: the defaults); model a Model or a model file path, needed by cmpc and drcmpc.
A planner warm-starts each solve from its previous plan when the new state is near it;
reset_warm_start() makes the next solve cold. Thread-safe: calls from several threads run
one after another, with the GIL released while they solve.)")
      .def(py::init(&makePyPlanner), py::arg("kind"), py::arg("config") = py::none(),
           py::arg("model") = py::none())
      .def("plan", &plan, py::arg("request") = py::none(),
           R"(Plans one request and returns a PlanResponse.

The request is a dict in the JSON API's schema (docs/api.md; 'planner' may be left out), or
keyword arguments: ego=[px, py, theta, v], obstacles=(n, 4) array or list of dicts,
u_prev=[a, delta], goal=[px, py], v_ref, y_ref, epsilon (a number or 'model'), alpha,
d_safe, request_id, obstacle_ids (ids of array rows; default 'obstacle-1', ...).
Raises FieldError (a ValueError naming the field) for a bad request; a solver failure is the
response's status ('fallback'), not an exception.)")
      .def(
          "reset_warm_start",
          [](PyPlanner& p) {
            SolveSection section;
            p.planner->resetWarmStart();
          },
          "Forget the previous solution: the next plan() starts cold.")
      .def_property_readonly("kind", [](const PyPlanner& p) { return toString(p.kind); })
      .def_property_readonly("config", [](const PyPlanner& p) { return Config{p.config}; })
      .def_property_readonly(
          "model",
          [](const PyPlanner& p) -> py::object {
            if (!p.model) return py::none();
            return py::cast(Model{p.model});
          },
          "The planner's Model (None for NMPC without one).")
      .def("__repr__", [](const PyPlanner& p) {
        return std::string("<drcmpc.Planner ") + toString(p.kind) + ">";
      });
}

}  // namespace drcmpc::python
