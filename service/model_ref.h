#pragma once
// How a request names a model: "name" (its active version) or "name@version".
#include <optional>
#include <string>

namespace drcmpc::service {

struct ModelRef {
  std::string name;
  std::optional<int> version;  // none: the active version
  std::string text() const { return version ? name + "@" + std::to_string(*version) : name; }
};

// Throws ApiError 400 (field "model") for a bad name or version.
ModelRef parseModelRef(const std::string& text);

}  // namespace drcmpc::service
