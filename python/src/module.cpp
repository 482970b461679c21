// The extension module drcmpc._drcmpc; the package drcmpc (python/drcmpc/__init__.py) re-exports
// it beside the pure-Python study reader. docs/python.md describes the API.
#include <pybind11/pybind11.h>

#include "python/src/errors.h"
#include "python/src/model.h"
#include "python/src/planner.h"
#include "python/src/response.h"
#include "python/src/simulate.h"
#include "python/src/train.h"

PYBIND11_MODULE(_drcmpc, m) {
  m.doc() = "drcmpc: distributionally robust contextual MPC among moving obstacles (C++ core).";
  m.attr("__version__") = DRCMPC_VERSION;
  drcmpc::python::bindErrors(m);
  drcmpc::python::bindResponse(m);
  drcmpc::python::bindModel(m);
  drcmpc::python::bindPlanner(m);
  drcmpc::python::bindSimulate(m);
  drcmpc::python::bindTrain(m);
}
