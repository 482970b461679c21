#pragma once
// An input error that names the offending field, thrown by the JSON readers in io/.
#include <stdexcept>
#include <string>

namespace drcmpc {

class FieldError : public std::invalid_argument {
 public:
  FieldError(std::string field, const std::string& message)
      : std::invalid_argument(field + ": " + message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

}  // namespace drcmpc
