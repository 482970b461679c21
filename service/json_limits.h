#pragma once
// Parsing a request body with limits. The nesting depth is checked on the raw text before the
// parser sees it: a body of a million '[' would otherwise cost a million nested values (and a
// deep recursion when they are destroyed) before any field could be checked.
#include <nlohmann/json.hpp>
#include <string_view>

namespace drcmpc::service {

// Deepest nesting of arrays and objects in text, ignoring brackets inside strings; stops counting
// once limit is exceeded (the result is then limit + 1).
int jsonNestingDepth(std::string_view text, int limit);

struct BodyLimits {
  int max_depth = 32;                  // http.max_json_depth
  std::size_t max_values = 250000;     // http.max_json_values
  std::size_t max_containers = 50000;  // http.max_json_containers
};

// Parses a body that must be a JSON object. Throws ApiError 400: "too_deep" (field "body") past
// max_depth, "too_large" (field "body") past max_values or max_containers, refused while parsing
// so that the rest is never built; "malformed_json" on a syntax error (with the byte offset),
// "invalid_request" when the value is not an object.
nlohmann::json parseBodyObject(std::string_view body, const BodyLimits& limits);
inline nlohmann::json parseBodyObject(std::string_view body, int max_depth) {
  return parseBodyObject(body, BodyLimits{max_depth});
}

}  // namespace drcmpc::service
