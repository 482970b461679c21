// drcmpc.simulate and drcmpc.Episode: one closed-loop episode exactly as `drcmpc simulate` runs
// it (cli/cmd_simulate.cpp): the offline configuration, the scenario drawn from the seed when it
// is randomised, one Simulator.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <limits>
#include <random>

#include "core/sim/simulator.h"
#include "io/episode_log.h"
#include "io/plan_json.h"
#include "io/scenario_json.h"
#include "python/src/convert.h"
#include "python/src/errors.h"
#include "python/src/model.h"
#include "python/src/planner.h"
#include "python/src/response.h"
#include "python/src/simulate.h"
#include "python/src/solve_lock.h"

namespace drcmpc::python {

namespace {

struct PyEpisode {
  std::shared_ptr<const Episode> e;
};

Scenario scenarioArgument(const py::handle& obj) {
  if (PyDict_Check(obj.ptr())) return scenarioFromJson(toJsonValue(obj, ""));
  return loadScenarioFile(pathString(obj, "scenario"));
}

PyEpisode simulate(const py::object& scenario, const py::object& planner,
                   const std::optional<std::string>& behavior, long long seed,
                   const py::object& epsilon, const std::optional<int>& steps,
                   const py::object& config, const py::object& model, double deadline) {
  const Scenario base = scenarioArgument(scenario);
  if (deadline < 0.0) raiseFieldError("deadline", "must be >= 0 seconds");
  if (seed < 0) raiseFieldError("seed", "must be >= 0");

  EgoPolicy ego;
  PlannerConfig base_config;
  std::shared_ptr<const CkmeModel> ckme;
  if (py::isinstance<PyPlanner>(planner)) {
    if (!config.is_none() || !model.is_none())
      throw py::type_error("simulate(): a Planner brings its config and model; pass neither");
    const PyPlanner& p = planner.cast<const PyPlanner&>();
    ego.planner = p.kind;
    base_config = p.config;
    ckme = p.model;
  } else {
    if (!PyUnicode_Check(planner.ptr()))
      throw py::type_error("simulate(): planner must be a planner name or a Planner");
    try {
      setEgoDriver(ego, planner.cast<std::string>());
    } catch (const std::invalid_argument& e) {
      raiseFieldError("planner", e.what());
    }
    base_config = configArgument(config);
    ckme = modelArgument(model);
  }
  if (!epsilon.is_none()) {
    if (PyUnicode_Check(epsilon.ptr())) {
      if (epsilon.cast<std::string>() != "model")
        raiseFieldError("epsilon", "must be a number >= 0 or 'model'");
      ego.epsilon_from_model = true;
    } else {
      const double e = epsilon.cast<double>();
      if (!(e >= 0.0)) raiseFieldError("epsilon", "must be a number >= 0 or 'model'");
      ego.epsilon = e;
    }
  }
  SimulationOptions opt;
  opt.seed = static_cast<std::uint64_t>(seed);
  if (steps) {
    if (*steps < 1) raiseFieldError("steps", "must be >= 1");
    opt.steps = *steps;
  }
  if (behavior) {
    try {
      opt.behavior = obstacleBehaviorFromName(*behavior);
    } catch (const std::invalid_argument& e) {
      raiseFieldError("behavior", e.what());
    }
  }

  auto episode = std::make_shared<Episode>();
  {
    SolveSection section;
    const PlannerConfig c = offlineConfig(base_config, deadline);
    std::shared_ptr<const FittedCkme> fitted;
    if (ckme) fitted = std::make_shared<const FittedCkme>(*ckme, c.features);
    // A scenario with randomised initial conditions is drawn from the seed, as the CLI does.
    std::mt19937_64 rng(opt.seed);
    const Scenario s = base.randomize.empty() ? base : sampleScenario(base, rng);
    Simulator sim(c, fitted);
    *episode = sim.run(s, ego, opt);  // std::invalid_argument "field: why" -> ValueError
  }
  return PyEpisode{std::move(episode)};
}

// (steps + 1, agents, 4): the true states at every step, then the final ones.
py::array_t<double> states(const Episode& e) {
  const size_t agents = e.agent_ids.size();
  const size_t k = e.steps.size();
  py::array_t<double> out({k + 1, agents, size_t{4}});
  auto a = out.mutable_unchecked<3>();
  for (size_t t = 0; t <= k; ++t) {
    const std::vector<State>& x = t < k ? e.steps[t].states : e.summary.final_states;
    for (size_t i = 0; i < agents; ++i)
      for (size_t c = 0; c < 4; ++c)
        a(t, i, c) = i < x.size() ? x[i][static_cast<Eigen::Index>(c)]
                                  : std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

template <typename T, typename F>
py::array_t<T> perStep(const Episode& e, F value) {
  py::array_t<T> out(e.steps.size());
  auto a = out.template mutable_unchecked<1>();
  for (size_t k = 0; k < e.steps.size(); ++k) a(k) = value(e.steps[k]);
  return out;
}

const StepRecord& stepAt(const Episode& e, long long k) {
  const long long n = static_cast<long long>(e.steps.size());
  if (k < 0) k += n;
  if (k < 0 || k >= n)
    throw py::index_error("step " + std::to_string(k) + " of " + std::to_string(n));
  return e.steps[static_cast<size_t>(k)];
}

}  // namespace

void bindSimulate(py::module_& m) {
  py::class_<PyEpisode>(m, "Episode", R"(One simulated episode (docs/episode-log.md), read-only.

K is the number of steps, A the number of agents (the ego first, then the obstacles in
scenario order). Arrays are float64 copies made when read.)")
      .def_property_readonly("scenario", [](const PyEpisode& s) { return s.e->scenario; })
      .def_property_readonly(
          "planner", [](const PyEpisode& s) { return s.e->planner; },
          "nmpc, cmpc, drcmpc, non_reactive or constant_velocity")
      .def_property_readonly(
          "agent_ids", [](const PyEpisode& s) { return s.e->agent_ids; },
          "'ego', then the obstacles")
      .def_property_readonly(
          "behaviors", [](const PyEpisode& s) { return s.e->behaviors; }, "per obstacle")
      .def_property_readonly("seed", [](const PyEpisode& s) { return s.e->seed; })
      .def_property_readonly(
          "dt", [](const PyEpisode& s) { return s.e->dt; }, "[s]")
      .def_property_readonly(
          "d_safe", [](const PyEpisode& s) { return s.e->d_safe; },
          "[m^2] the squared safety distance (the threshold is its square root)")
      .def_property_readonly("model_name", [](const PyEpisode& s) { return s.e->model_name; })
      .def_property_readonly("model_version", [](const PyEpisode& s) { return s.e->model_version; })
      .def_property_readonly(
          "steps", [](const PyEpisode& s) { return s.e->steps.size(); }, "K")
      .def_property_readonly(
          "t",
          [](const PyEpisode& s) {
            return perStep<double>(*s.e, [](const StepRecord& r) { return r.t; });
          },
          "(K,) [s] the time of each step")
      .def_property_readonly(
          "states", [](const PyEpisode& s) { return states(*s.e); },
          "(K+1, A, 4) [px m, py m, theta rad, v m/s] true states at t = 0, dt, .., K dt")
      .def_property_readonly(
          "controls",
          [](const PyEpisode& s) {
            py::array_t<double> out({s.e->steps.size(), size_t{2}});
            auto a = out.mutable_unchecked<2>();
            for (size_t k = 0; k < s.e->steps.size(); ++k)
              for (size_t c = 0; c < 2; ++c) {
                const auto& u = s.e->steps[k].response.controls;
                a(k, c) = u.empty() ? std::numeric_limits<double>::quiet_NaN()
                                    : u.front()[static_cast<Eigen::Index>(c)];
              }
            return out;
          },
          "(K, 2) [a m/s^2, delta rad] the ego's applied control u(0) per step")
      .def_property_readonly(
          "distance",
          [](const PyEpisode& s) {
            const py::array_t<double> x = states(*s.e);
            auto a = x.unchecked<3>();
            const py::ssize_t obstacles = a.shape(1) - 1;
            py::array_t<double> out({a.shape(0), obstacles});
            auto d = out.mutable_unchecked<2>();
            for (py::ssize_t t = 0; t < a.shape(0); ++t)
              for (py::ssize_t o = 0; o < obstacles; ++o)
                d(t, o) = std::hypot(a(t, o + 1, 0) - a(t, 0, 0), a(t, o + 1, 1) - a(t, 0, 1));
            return out;
          },
          "(K+1, A-1) [m] the ego's distance to each obstacle (rear-axle points)")
      .def_property_readonly(
          "statuses",
          [](const PyEpisode& s) {
            std::vector<std::string> out;
            for (const StepRecord& r : s.e->steps) out.push_back(toString(r.response.status));
            return out;
          },
          "per step: the ego's plan status")
      .def_property_readonly(
          "solve_ms",
          [](const PyEpisode& s) {
            return perStep<double>(*s.e, [](const StepRecord& r) { return r.response.solve_ms; });
          },
          "(K,) [ms] the ego's solve time per step")
      .def_property_readonly(
          "iterations",
          [](const PyEpisode& s) {
            return perStep<long long>(*s.e,
                                      [](const StepRecord& r) { return r.response.iterations; });
          },
          "(K,) int64: Ipopt iterations per step")
      .def_property_readonly(
          "summary",
          [](const PyEpisode& s) {
            return toPython(summaryRecordJson(s.e->summary, s.e->agent_ids));
          },
          "The log's summary record as a dict (min_distance_m, violation, statuses, ...)")
      .def(
          "response",
          [](const PyEpisode& s, long long k) {
            return wrapResponse(PlanResponse(stepAt(*s.e, k).response),
                                std::numeric_limits<double>::quiet_NaN());
          },
          py::arg("k"), "The ego's PlanResponse at step k.")
      .def(
          "request",
          [](const PyEpisode& s, long long k) { return toPython(toJson(stepAt(*s.e, k).request)); },
          py::arg("k"), "The ego's plan request at step k, as a dict.")
      .def(
          "records",
          [](const PyEpisode& s) {
            const JsonLines lines = parseJsonLines(episodeLogText(*s.e), "episode");
            py::list out;
            for (const auto& r : lines.records) out.append(toPython(r));
            return out;
          },
          "The episode log's records (header, steps, summary) as dicts.")
      .def(
          "write_log",
          [](const PyEpisode& s, const py::object& path) {
            writeEpisodeLog(*s.e, pathString(path, "path"));
          },
          py::arg("path"), "Writes the episode log (JSON Lines), as `drcmpc simulate --out`.")
      .def(
          "summary_text", [](const PyEpisode& s) { return episodeSummaryText(*s.e); },
          "The summary table `drcmpc simulate` prints.")
      .def("__repr__", [](const PyEpisode& s) {
        return "<drcmpc.Episode " + s.e->scenario + " " + s.e->planner + ", " +
               std::to_string(s.e->steps.size()) + " steps>";
      });

  m.def("simulate", &simulate, py::arg("scenario"), py::arg("planner") = "nmpc",
        py::arg("behavior") = py::none(), py::arg("seed") = 1, py::arg("epsilon") = py::none(),
        py::arg("steps") = py::none(), py::kw_only(), py::arg("config") = py::none(),
        py::arg("model") = py::none(), py::arg("deadline") = 0.0,
        R"(Runs one closed-loop episode, as `drcmpc simulate` does, and returns an Episode.

scenario: a scenario file path (config/scenarios/) or a dict in its schema.
planner: 'nmpc', 'cmpc', 'drcmpc', 'non_reactive', 'constant_velocity', or a Planner
  (whose kind, config and model are used; the episode builds its own planners).
behavior: overrides every obstacle's ('neutral', 'cooperative', 'adversarial',
  'constant_velocity'). seed: observation noise and randomised initial conditions.
epsilon: DRCMPC's radius, a number or 'model'. steps: default the scenario's.
config, model: as for Planner (only with a planner name). deadline: a per-solve deadline in
  seconds (0: none, so the outcome depends on the seed only).)");
}

}  // namespace drcmpc::python
