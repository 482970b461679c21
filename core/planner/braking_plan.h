#pragma once
// The last rung of the solve ladder: a plan that needs no solver.
#include <vector>

#include "core/model/bicycle.h"
#include "core/planner/plan_types.h"
#include "core/planner/planner_config.h"

namespace drcmpc {

// The braking plan of the fallback path (also used by tests): a = max(a_min, -v/Ts), and delta
// steers theta back to 0 (mod 2 pi), in one step when the steering bound allows.
void brakingPlan(const PlannerConfig& config, const State& x0, std::vector<Control>& controls,
                 std::vector<State>& states);

// The one braking response, for the planner's last rung and for the service when no planner
// could answer: `out` keeps what identifies it (request id, planner, model, the attempts and
// message so far) and gets the braking plan from r.ego as its whole solution (constant-velocity
// predictions of r's obstacles; no risk, radii, support, cost or slack of any earlier plan),
// status fallback with `cause`, "braking plan" appended to the message and a braking attempt.
void brake(const PlannerConfig& config, const PlanRequest& r, FallbackCause cause,
           PlanResponse& out);

}  // namespace drcmpc
