#pragma once
// Plan requests and responses as JSON (docs/api.md). The readers throw FieldError naming the
// field; numbers must be JSON numbers (no strings), and unknown top-level fields are rejected so
// that typos do not silently fall back to defaults.
#include <nlohmann/json.hpp>

#include "core/planner/plan_types.h"
#include "io/json_field_error.h"

namespace drcmpc {

PlanRequest planRequestFromJson(const nlohmann::json& j);
nlohmann::json toJson(const PlanRequest& r);
nlohmann::json toJson(const PlanResponse& r);
// The reverse of toJson(PlanResponse), for clients of the HTTP API (drcmpc-client drive): a
// null risk entry reads back as -inf (a vacuous bound, written as null). Throws FieldError
// naming the field; fields it does not know are ignored (a newer service may add some).
PlanResponse planResponseFromJson(const nlohmann::json& j);

}  // namespace drcmpc
