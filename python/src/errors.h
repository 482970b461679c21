#pragma once
// The module's exceptions. Every input error is a drcmpc.FieldError (a ValueError) whose message
// is "field: why" and whose .field attribute names the field, exactly as the CLI and the service
// report it. A model store's file system failure is an OSError. A solver failure is never an
// exception: it is the response's status.
#include <pybind11/pybind11.h>

#include <string>

namespace drcmpc::python {

namespace py = pybind11;

// Creates drcmpc.FieldError and registers the translators of drcmpc::FieldError, StoreError and
// std::invalid_argument.
void bindErrors(py::module_& m);

// Raises drcmpc.FieldError from C++ (throws py::error_already_set).
[[noreturn]] void raiseFieldError(const std::string& field, const std::string& message);
// The same with the whole message given (it already starts with "field: ", as an invalid
// PlanResponse's does).
[[noreturn]] void raiseFieldErrorMessage(const std::string& field, const std::string& what);

}  // namespace drcmpc::python
