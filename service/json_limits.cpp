#include "service/json_limits.h"
#include "io/json_read.h"

#include "service/api_error.h"

namespace drcmpc::service {

int jsonNestingDepth(std::string_view text, int limit) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (char c : text) {
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > deepest) deepest = depth;
      if (deepest > limit) return deepest;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

nlohmann::json parseBodyObject(std::string_view body, const BodyLimits& limits) {
  const int max_depth = limits.max_depth;
  if (jsonNestingDepth(body, max_depth) > max_depth)
    throw ApiError(400, "too_deep",
                   "body: JSON nesting deeper than " + std::to_string(max_depth) + " levels",
                   "body");
  nlohmann::json j;
  try {
    // FieldError on a duplicate key; SizeExceeded past the counts.
    j = json_read::parseStrict(body, {limits.max_values, limits.max_containers});
  } catch (const json_read::SizeExceeded& e) {
    throw ApiError(400, "too_large",
                   std::string("body: ") + e.what() +
                       (e.containers ? " (http.max_json_containers)" : " (http.max_json_values)"),
                   "body");
  } catch (const nlohmann::json::parse_error& e) {
    if (e.id == json_read::kNumberOverflow)  // 1e999; JSON has no infinities
      throw ApiError(400, "malformed_json", "body: a number is too large for a double", "body");
    throw ApiError(400, "malformed_json",
                   "body is not valid JSON (at byte " + std::to_string(e.byte) + ")", "body");
  } catch (const nlohmann::json::exception& e) {
    // out_of_range 406: a number too large for a double (1e999); JSON has no infinities.
    throw ApiError(400, "malformed_json", std::string("body: ") + e.what(), "body");
  }
  if (!j.is_object()) throw ApiError(400, "invalid_request", "body must be a JSON object", "body");
  return j;
}

}  // namespace drcmpc::service
