#pragma once
// drcmpc.Model (a CKME model, docs/model-format.md), drcmpc.ModelStore (io/model_store.h) and
// drcmpc.fixture_model (trainer/fixture_model.h).
#include <pybind11/pybind11.h>

#include <memory>

#include "core/predict/ckme_model.h"

namespace drcmpc::python {

namespace py = pybind11;

// Immutable once made: planners share it.
struct Model {
  std::shared_ptr<const CkmeModel> m;
};

// A Model, or a str/PathLike naming a model file; None gives null.
std::shared_ptr<const CkmeModel> modelArgument(const py::handle& obj);

void bindModel(py::module_& m);

}  // namespace drcmpc::python
