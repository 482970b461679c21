#pragma once
// drcmpc.simulate and drcmpc.Episode (core/sim/simulator.h, io/episode_log.h).
#include <pybind11/pybind11.h>

namespace drcmpc::python {

void bindSimulate(pybind11::module_& m);

}  // namespace drcmpc::python
