#pragma once
// The DDS types of idl/drcmpc.idl and the core's PlanRequest / PlanResponse, field for field
// (docs/api.md; an optional JSON number is a has_X flag and a value on the wire). The JSON of
// the same requests and responses is io/plan_json.h and io/wire_json.h.
#include <optional>
#include <string>

#include "core/planner/plan_types.h"
#include "idl/drcmpc.h"
#include "io/wire_json.h"

namespace drcmpc::dds {

msg::PlanRequestMsg toMsg(const PlanRequest& r, const std::string& client_id,
                          const std::string& model);
WireRequest fromMsg(const msg::PlanRequestMsg& m);

msg::PlanResponseMsg toMsg(const PlanResponse& r, const std::string& client_id);
// A response that is not a plan (status "busy", or a refusal before planning).
msg::PlanResponseMsg statusMsg(const std::string& client_id, const std::string& request_id,
                               const std::string& status, const std::string& message,
                               const std::string& field);
// The PlanResponse of a message whose status is a plan status (solved, solved_soft, fallback,
// invalid); nullopt for "busy" and other non-plan statuses, and for a support list out of
// order.
std::optional<PlanResponse> responseFromMsg(const msg::PlanResponseMsg& m);

}  // namespace drcmpc::dds
