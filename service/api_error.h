#pragma once
// The one error type of the HTTP API: a status and the body {"error": {"code", "message",
// "field"}}. Handlers throw it; the server turns it into the response, so every refusal has the
// same shape and no handler half-writes a response before failing.
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace drcmpc::service {

class ApiError : public std::runtime_error {
 public:
  ApiError(int status, std::string code, const std::string& message, std::string field = "")
      : std::runtime_error(message),
        status_(status),
        code_(std::move(code)),
        field_(std::move(field)) {}
  int status() const { return status_; }
  const std::string& code() const { return code_; }
  const std::string& field() const { return field_; }

  nlohmann::json body() const {
    nlohmann::json e = {{"code", code_}, {"message", what()}};
    e["field"] = field_.empty() ? nlohmann::json(nullptr) : nlohmann::json(field_);
    return {{"error", e}};
  }

 private:
  int status_;
  std::string code_;
  std::string field_;
};

}  // namespace drcmpc::service
