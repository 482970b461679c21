#include "python/src/convert.h"

#include <pybind11/numpy.h>

#include <cmath>

#include "io/json_field_error.h"

namespace drcmpc::python {

namespace {

std::string typeName(const py::handle& obj) {
  return py::str(py::type::handle_of(obj).attr("__name__")).cast<std::string>();
}

bool isNumpyGeneric(const py::handle& obj) {
  // Leaked on purpose: a static py::object would be released after the interpreter is gone.
  static const py::handle generic =
      py::object(py::module_::import("numpy").attr("generic")).release();
  return py::isinstance(obj, generic);
}

bool isNumpyArray(const py::handle& obj) {
  static const py::handle ndarray =
      py::object(py::module_::import("numpy").attr("ndarray")).release();
  return py::isinstance(obj, ndarray);
}

// A float array's values read straight from its buffer (shape kept as nested arrays): the
// numpy keyword form of a request skips building Python lists.
nlohmann::json floatArrayJson(const double* data, const py::ssize_t* shape, py::ssize_t ndim) {
  nlohmann::json out = nlohmann::json::array();
  if (ndim == 1) {
    for (py::ssize_t k = 0; k < shape[0]; ++k) out.push_back(data[k]);
    return out;
  }
  py::ssize_t inner = 1;
  for (py::ssize_t d = 1; d < ndim; ++d) inner *= shape[d];
  for (py::ssize_t k = 0; k < shape[0]; ++k)
    out.push_back(floatArrayJson(data + k * inner, shape + 1, ndim - 1));
  return out;
}

}  // namespace

nlohmann::json toJsonValue(const py::handle& obj, const std::string& field) {
  if (obj.is_none()) return nullptr;
  // bool before int: True is an int in Python.
  if (PyBool_Check(obj.ptr())) return obj.cast<bool>();
  if (PyLong_Check(obj.ptr())) {
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(obj.ptr(), &overflow);
    if (overflow != 0) throw FieldError(field, "is an integer too large for a number");
    return v;
  }
  if (PyFloat_Check(obj.ptr())) return PyFloat_AS_DOUBLE(obj.ptr());
  if (PyUnicode_Check(obj.ptr())) return obj.cast<std::string>();
  if (PyDict_Check(obj.ptr())) {
    nlohmann::json out = nlohmann::json::object();
    for (auto item : py::reinterpret_borrow<py::dict>(obj)) {
      if (!PyUnicode_Check(item.first.ptr()))
        throw FieldError(field.empty() ? "request" : field,
                         "keys must be strings, got " + typeName(item.first));
      const std::string key = item.first.cast<std::string>();
      out[key] = toJsonValue(item.second, field.empty() ? key : field + "." + key);
    }
    return out;
  }
  if (PyList_Check(obj.ptr()) || PyTuple_Check(obj.ptr())) {
    nlohmann::json out = nlohmann::json::array();
    size_t k = 0;
    for (auto item : obj) out.push_back(toJsonValue(item, field + "[" + std::to_string(k++) + "]"));
    return out;
  }
  if (isNumpyArray(obj)) {
    const auto a = py::reinterpret_borrow<py::array>(obj);
    if (a.dtype().kind() == 'f' && a.ndim() >= 1) {
      const auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
      return floatArrayJson(d.data(), d.shape(), d.ndim());
    }
  }
  if (isNumpyArray(obj) || isNumpyGeneric(obj)) return toJsonValue(obj.attr("tolist")(), field);
  throw FieldError(field.empty() ? "request" : field,
                   "a " + typeName(obj) + " is not a JSON value (dict, list, str, number, None)");
}

py::object toPython(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
    case nlohmann::json::value_t::discarded:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<long long>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<unsigned long long>());
    case nlohmann::json::value_t::number_float: {
      const double v = j.get<double>();
      if (!std::isfinite(v)) return py::none();
      return py::float_(v);
    }
    case nlohmann::json::value_t::string:
      return py::str(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
      py::list out;
      for (const auto& v : j) out.append(toPython(v));
      return out;
    }
    case nlohmann::json::value_t::object: {
      py::dict out;
      for (auto it = j.begin(); it != j.end(); ++it) out[py::str(it.key())] = toPython(it.value());
      return out;
    }
    case nlohmann::json::value_t::binary:
      break;
  }
  throw std::runtime_error("unexpected binary JSON value");
}

std::string pathString(const py::handle& obj, const char* argument) {
  static const py::handle fspath = py::object(py::module_::import("os").attr("fspath")).release();
  try {
    return fspath(obj).cast<std::string>();
  } catch (const py::error_already_set&) {
    throw py::type_error(std::string(argument) + ": expected a str or os.PathLike path, got " +
                         typeName(obj));
  } catch (const py::cast_error&) {
    throw py::type_error(std::string(argument) +
                         ": expected a str path (bytes paths are not "
                         "supported)");
  }
}

}  // namespace drcmpc::python
