#pragma once
// drcmpc.train (trainer/model_update.h).
#include <pybind11/pybind11.h>

namespace drcmpc::python {

void bindTrain(pybind11::module_& m);

}  // namespace drcmpc::python
