#pragma once
// drcmpc.PlannerConfig and drcmpc.Planner: the planners of core/planner/planner.h, fed the request
// through io/plan_json.h's reader, the one `drcmpc plan` and the service use.
#include <pybind11/pybind11.h>

#include <memory>

#include "core/planner/planner.h"
#include "core/predict/ckme_model.h"

namespace drcmpc::python {

namespace py = pybind11;

struct Config {
  PlannerConfig c;
};

// A PlannerConfig, a dict (config/planner.json's schema), a str/PathLike naming such a file, or
// None (the defaults).
PlannerConfig configArgument(const py::handle& obj);

struct PyPlanner {
  PlannerKind kind;
  PlannerConfig config;
  std::shared_ptr<const CkmeModel> model;  // null for NMPC without one
  std::unique_ptr<Planner> planner;

  PyPlanner() = default;
  PyPlanner(PyPlanner&&) = default;
  // Tearing the solver down ends its MUMPS instance: under the solve lock, never beside another
  // thread's solve (python/src/solve_lock.h).
  ~PyPlanner();
};

void bindPlanner(py::module_& m);

}  // namespace drcmpc::python
