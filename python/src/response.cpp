// The binding of PlanResponse. Arrays:
//   states, controls       views into the response's own storage (no copy): std::vector of
//                          fixed-size Eigen vectors is one contiguous block of doubles; the array
//                          keeps the response alive and is read-only
//   everything per obstacle and step (predictions, risk, epsilon_effective, dr_support_margin,
//                          saturation_radius, distance_to_distributions, support) copied on access (a vector of vectors is not one block); a few hundred
//                          doubles at most, measured in bench/python_bench.py
#include "python/src/response.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <limits>

#include "io/plan_json.h"
#include "python/src/convert.h"

namespace drcmpc::python {

namespace {

struct Response {
  PlanResponse r;
  double plan_call_ms;
};

// A read-only (rows x cols) view of `rows` fixed-size vectors of `cols` doubles, kept alive by
// `owner`.
template <typename Vector>
py::array rowsView(const std::vector<Vector>& rows, py::handle owner) {
  constexpr py::ssize_t cols = Vector::RowsAtCompileTime;
  static_assert(sizeof(Vector) == cols * sizeof(double), "rows must be packed doubles");
  if (rows.empty()) return py::array_t<double>(std::vector<py::ssize_t>{0, cols});
  py::array out(
      py::dtype::of<double>(), {static_cast<py::ssize_t>(rows.size()), cols},
      {cols * static_cast<py::ssize_t>(sizeof(double)), static_cast<py::ssize_t>(sizeof(double))},
      rows.front().data(), owner);
  py::detail::array_proxy(out.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return out;
}

// (obstacles x steps), copied; (0, 0) when empty. Ragged rows (never produced by the planners)
// are padded with NaN rather than refused.
py::array_t<double> matrixCopy(const std::vector<std::vector<double>>& m) {
  size_t cols = 0;
  for (const auto& row : m) cols = std::max(cols, row.size());
  py::array_t<double> out({m.size(), cols});
  auto a = out.mutable_unchecked<2>();
  for (size_t i = 0; i < m.size(); ++i)
    for (size_t k = 0; k < cols; ++k)
      a(i, k) = k < m[i].size() ? m[i][k] : std::numeric_limits<double>::quiet_NaN();
  return out;
}

py::array_t<double> predictions(const PlanResponse& r) {
  size_t steps = 0;
  for (const auto& o : r.obstacles) steps = std::max(steps, o.predicted.size());
  py::array_t<double> out({r.obstacles.size(), steps, size_t{2}});
  auto a = out.mutable_unchecked<3>();
  for (size_t i = 0; i < r.obstacles.size(); ++i)
    for (size_t k = 0; k < steps; ++k)
      for (size_t c = 0; c < 2; ++c)
        a(i, k, c) = k < r.obstacles[i].predicted.size()
                         ? r.obstacles[i].predicted[k][static_cast<Eigen::Index>(c)]
                         : std::numeric_limits<double>::quiet_NaN();
  return out;
}

// (n, 2) [m], copied.
py::array_t<double> pointsCopy(const std::vector<Eigen::Vector2d>& ps) {
  py::array_t<double> out({ps.size(), size_t{2}});
  auto a = out.mutable_unchecked<2>();
  for (size_t k = 0; k < ps.size(); ++k) {
    a(k, 0) = ps[k].x();
    a(k, 1) = ps[k].y();
  }
  return out;
}

// Per obstacle, per step: {samples, weights, box, cells} as the JSON API's support (box None
// without one).
py::list supportCopy(const PlanResponse& r) {
  py::list obstacles;
  for (const ObstaclePrediction& o : r.obstacles) {
    py::list steps;
    for (const StepSupport& s : o.support) {
      py::dict d;
      d["samples"] = pointsCopy(s.samples);
      d["weights"] = py::array_t<double>(s.weights.size(), s.weights.data());
      d["box"] = s.has_box ? py::object(pointsCopy({s.box_lo, s.box_hi})) : py::none();
      d["cells"] = pointsCopy(s.cells);
      steps.append(d);
    }
    obstacles.append(steps);
  }
  return obstacles;
}

}  // namespace

py::object wrapResponse(PlanResponse&& response, double plan_call_ms) {
  return py::cast(Response{std::move(response), plan_call_ms});
}

void bindResponse(py::module_& m) {
  py::class_<Response>(m, "PlanResponse", R"(The planner's answer to one request (docs/api.md).

Units are SI, angles in rad; N is the planner's horizon and n the number of obstacles.
Arrays are float64. states and controls are read-only views into the response (no copy);
the per-obstacle arrays are copied when read.)")
      .def_property_readonly(
          "status", [](const Response& s) { return toString(s.r.status); },
          "'solved', 'solved_soft' or 'fallback' (a braking plan). Invalid requests raise "
          "FieldError instead of returning.")
      .def_property_readonly(
          "ok", [](const Response& s) { return s.r.status != PlanStatus::Fallback; },
          "True unless the planner fell back to braking.")
      .def_property_readonly("request_id", [](const Response& s) { return s.r.request_id; })
      .def_property_readonly(
          "message", [](const Response& s) { return s.r.message; },
          "What happened, when not simply solved.")
      .def_property_readonly(
          "fallback_cause",
          [](const Response& s) -> py::object {
            if (s.r.fallback_cause == FallbackCause::None) return py::none();
            return py::str(toString(s.r.fallback_cause));
          },
          "Status 'fallback': why it braked ('not_converged', 'check_rejected', "
          "'internal_error', 'worker_lost' or 'deadline'); None otherwise.")
      .def_property_readonly(
          "planner", [](const Response& s) { return s.r.planner; }, "'nmpc', 'cmpc' or 'drcmpc'.")
      .def_property_readonly(
          "model_name", [](const Response& s) { return s.r.model_name; },
          "The CKME model's name ('' for NMPC).")
      .def_property_readonly("model_version", [](const Response& s) { return s.r.model_version; })
      .def_property_readonly(
          "states", [](py::object self) { return rowsView(self.cast<Response&>().r.states, self); },
          "(N+1, 4) [px m, py m, theta rad, v m/s]: x(0) (the request's ego) .. x(N).")
      .def_property_readonly(
          "controls",
          [](py::object self) { return rowsView(self.cast<Response&>().r.controls, self); },
          "(N, 2) [a m/s^2, delta rad]: u(0) .. u(N-1); u(0) is the one to apply.")
      .def_property_readonly(
          "predictions", [](const Response& s) { return predictions(s.r); },
          "(n, N, 2) [m]: each obstacle's predicted positions p_obs(1..N) (the mean prediction "
          "for CKME).")
      .def_property_readonly(
          "obstacle_ids",
          [](const Response& s) {
            std::vector<std::string> ids;
            for (const auto& o : s.r.obstacles) ids.push_back(o.id);
            return ids;
          },
          "The obstacles' ids, in the order of the arrays' first axis.")
      .def_property_readonly(
          "predictors",
          [](const Response& s) {
            std::vector<std::string> p;
            for (const auto& o : s.r.obstacles) p.push_back(o.predictor);
            return p;
          },
          "Per obstacle: 'constant_velocity' or 'ckme'.")
      .def_property_readonly(
          "risk", [](const Response& s) { return matrixCopy(s.r.risk); },
          "DRCMPC: (n, N) [m^2] certified DR-CVaR bound per obstacle and step (<= 0: the "
          "constraint holds; -inf: vacuous). (0, 0) for NMPC and CMPC.")
      .def_property_readonly(
          "epsilon",
          [](const Response& s) {
            return py::array_t<double>(s.r.epsilon.size(), s.r.epsilon.data());
          },
          "DRCMPC: (N,) the requested MMD radius per step; (0,) otherwise.")
      .def_property_readonly(
          "epsilon_effective", [](const Response& s) { return matrixCopy(s.r.epsilon_effective); },
          "DRCMPC: (n, N) the radius the constraint used per obstacle and step (the requested "
          "one widened to reach the distributions); (0, 0) otherwise.")
      .def_property_readonly(
          "dr_support", [](const Response& s) { return s.r.dr_support; },
          "DRCMPC: 'samples' or 'reachable'; '' otherwise.")
      .def_property_readonly(
          "dr_support_margin", [](const Response& s) { return matrixCopy(s.r.dr_support_margin); },
          "DRCMPC on the reachable support: (n, N) the radius added for the grid cells; "
          "(0, 0) otherwise.")
      .def_property_readonly(
          "saturation_radius", [](const Response& s) { return matrixCopy(s.r.saturation_radius); },
          "DRCMPC: (n, N) the smallest radius at which the worst-case CVaR equals the largest "
          "support loss (larger radii change nothing; NaN when not finite); (0, 0) otherwise.")
      .def_property_readonly(
          "distance_to_distributions",
          [](const Response& s) { return matrixCopy(s.r.distance_to_distributions); },
          "DRCMPC: (n, N) the MMD distance from the CKME embedding to the nearest probability "
          "distribution on the support; (0, 0) otherwise.")
      .def_property_readonly(
          "dr_centre", [](const Response& s) { return s.r.dr_centre; },
          "DRCMPC: the ball's centre, 'distribution' or 'embedding'; '' otherwise.")
      .def_property_readonly(
          "dr_kernel_length", [](const Response& s) { return s.r.dr_kernel_length; },
          "DRCMPC: the length scale [m] of the kernel that measures the ball; 0 otherwise.")
      .def_property_readonly(
          "support", [](const Response& s) { return supportCopy(s.r); },
          "DRCMPC with report_support=True: per obstacle a list of N dicts (step i at [i-1]): "
          "samples (m, 2) [m], weights (m + c,), box (2, 2) [[xmin, ymin], [xmax, ymax]] or "
          "None, cells (c, 2) [m]. Per obstacle an empty list otherwise.")
      .def_property_readonly(
          "iterations", [](const Response& s) { return s.r.iterations; },
          "Ipopt iterations over all attempts.")
      .def_property_readonly(
          "solve_ms", [](const Response& s) { return s.r.solve_ms; },
          "Wall time of the C++ plan() [ms].")
      .def_property_readonly(
          "cost", [](const Response& s) { return s.r.cost; }, "Tracking cost of the returned plan.")
      .def_property_readonly(
          "max_slack", [](const Response& s) { return s.r.max_slack; },
          "solved_soft: the largest L1 slack of a softened safety row [m^2].")
      .def_property_readonly(
          "_plan_call_ms", [](const Response& s) { return s.plan_call_ms; },
          "Wall time of the whole C++ Planner::plan() call [ms] (solve_ms and the copying "
          "around it), for measuring the binding's overhead; NaN for an episode's responses.")
      .def_property_readonly(
          "solver_status", [](const Response& s) { return s.r.solver_status; },
          "The last Ipopt attempt's status.")
      .def_property_readonly("warm_started", [](const Response& s) { return s.r.warm_started; })
      .def_property_readonly(
          "attempts",
          [](const Response& s) {
            py::list out;
            for (const PlanAttempt& a : s.r.attempts) {
              py::dict d;
              d["kind"] = a.kind;
              d["status"] = a.status;
              d["iterations"] = a.iterations;
              d["ms"] = a.ms;
              d["evaluation_errors"] = a.evaluation_errors;
              out.append(d);
            }
            return out;
          },
          "Each solve tried, in order: dicts with kind, status, iterations, ms and "
          "evaluation_errors (trial points at which a safety row could not be evaluated).")
      .def(
          "to_dict", [](const Response& s) { return toPython(toJson(s.r)); },
          "The response as the JSON API writes it (docs/api.md): what `drcmpc plan` prints, "
          "parsed (non-finite numbers are None).")
      .def_static(
          "from_dict",
          [](const py::object& d) {
            return wrapResponse(planResponseFromJson(toJsonValue(d, "")),
                                std::numeric_limits<double>::quiet_NaN());
          },
          py::arg("response"),
          "The reverse of to_dict(): a response of the JSON API (for example a service's answer) "
          "as a PlanResponse. Raises FieldError naming a bad field.")
      .def("__repr__", [](const Response& s) {
        return "<drcmpc.PlanResponse " + std::string(toString(s.r.status)) +
               " planner=" + s.r.planner + " iterations=" + std::to_string(s.r.iterations) + ">";
      });
}

}  // namespace drcmpc::python
