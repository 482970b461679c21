#pragma once
// The JSON of what travels beside a plan: who asks and for which model (a request body's
// client_id and model, docs/api.md), and a response that is not a plan (status "busy", or a
// refusal before planning). The DDS side of the same messages is wire/dds_convert.h.
#include <nlohmann/json.hpp>
#include <string>

#include "core/planner/plan_types.h"

namespace drcmpc {

// A plan request with its routing: the body of POST /v1/plan and a DDS PlanRequestMsg alike.
struct WireRequest {
  PlanRequest request;
  std::string client_id;
  std::string model;  // "" : the default model
};

// A PlanRequest as the wire request of a JSON body (for clients that read request files).
// Throws FieldError naming the field.
WireRequest wireRequestFromJson(const nlohmann::json& j);

// {"request_id", "status", "message"[, "field"]}: the JSON of a response that carries no plan.
nlohmann::json statusResponseJson(const std::string& request_id, const std::string& status,
                                  const std::string& message, const std::string& field);

}  // namespace drcmpc
