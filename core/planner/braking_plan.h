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

// Writes the braking plan from r.ego into `out` (controls, states, constant-velocity
// predictions of r's obstacles) and clears everything a solved plan would carry (risk, radii,
// cost, slack).
void fillBrakingPlan(const PlannerConfig& config, const PlanRequest& r, PlanResponse& out);

}  // namespace drcmpc
