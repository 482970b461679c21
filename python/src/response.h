#pragma once
// drcmpc.PlanResponse: a plan's response with its arrays as numpy arrays. The binding of
// PlanResponse (core/planner/plan_types.h) lives in response.cpp alone, so that a change of the
// response struct changes one file of the module.
#include <pybind11/pybind11.h>

#include "core/planner/plan_types.h"

namespace drcmpc::python {

namespace py = pybind11;

void bindResponse(py::module_& m);
// The response as a Python drcmpc.PlanResponse (owns it; arrays view or copy out of it).
// plan_call_ms: the wall time of the C++ Planner::plan() call that made it, as the binding timed
// it (bench/python_bench.py subtracts it from the Python call's); NaN when not planned here.
py::object wrapResponse(PlanResponse&& response, double plan_call_ms);

}  // namespace drcmpc::python
