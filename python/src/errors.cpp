#include "python/src/errors.h"

#include "io/json_field_error.h"
#include "io/model_store.h"

namespace drcmpc::python {

namespace {

py::handle fieldErrorType;  // drcmpc.FieldError, set once by bindErrors

void setFieldError(const std::string& field, const std::string& what) {
  py::object error = fieldErrorType(what);
  error.attr("field") = field;
  PyErr_SetObject(fieldErrorType.ptr(), error.ptr());
}

}  // namespace

void raiseFieldError(const std::string& field, const std::string& message) {
  setFieldError(field, field + ": " + message);
  throw py::error_already_set();
}

void raiseFieldErrorMessage(const std::string& field, const std::string& what) {
  setFieldError(field, what);
  throw py::error_already_set();
}

void bindErrors(py::module_& m) {
  fieldErrorType = py::handle(PyErr_NewExceptionWithDoc(
      "drcmpc.FieldError",
      "Bad input. str(e) is 'field: why'; e.field names the field (e.g. 'ego.v', "
      "'obstacles[1].px', 'steps[2].Z'), as the CLI and the service report it.",
      PyExc_ValueError, nullptr));
  m.attr("FieldError") = fieldErrorType;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const FieldError& e) {
      setFieldError(e.field(), e.what());
    } catch (const StoreError& e) {
      if (e.kind() == StoreError::Kind::Io)
        PyErr_SetString(PyExc_OSError, e.what());
      else
        setFieldError(e.field(), e.what());
    }
  });
}

}  // namespace drcmpc::python
