#pragma once
// Python objects <-> JSON values, the one bridge between the module's arguments and the JSON
// readers of io/ (so that a dict from Python is read by exactly the code that reads the CLI's and
// the service's requests).
#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>
#include <string>

namespace drcmpc::python {

namespace py = pybind11;

// dict, list, tuple, str, bool, int, float, None, numpy arrays and numpy scalars. Anything else
// throws FieldError(field, "...") naming where it was found ("ego.px", "obstacles[1]").
nlohmann::json toJsonValue(const py::handle& obj, const std::string& field);

// JSON -> Python. Non-finite doubles become None, as they do when the JSON is written out
// (nlohmann::json::dump), so that to_dict() equals the CLI's parsed output.
py::object toPython(const nlohmann::json& j);

// A str or os.PathLike as a file system path.
std::string pathString(const py::handle& obj, const char* argument);

}  // namespace drcmpc::python
