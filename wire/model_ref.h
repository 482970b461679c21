#pragma once
// How a request names a model: "name" (its active version) or "name@version". The one reading
// of that text, for the service (HTTP and DDS requests) and its clients alike.
#include <optional>
#include <string>

namespace drcmpc::wire {

struct ModelRef {
  std::string name;
  std::optional<int> version;  // none: the active version
  std::string text() const { return version ? name + "@" + std::to_string(*version) : name; }
};

// Throws FieldError (field "model") for a bad name or version.
ModelRef parseModelRef(const std::string& text);

}  // namespace drcmpc::wire
