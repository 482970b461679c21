#pragma once
// `drcmpc plan`'s reading of the dial's range (docs/robustness.md): per obstacle and step, the
// saturation radius and the distance from the CKME embedding to the distributions, as a table
// for a person (stderr; stdout stays the response's JSON).
#include <string>

#include "core/planner/plan_types.h"

namespace drcmpc {

// "" when the response has neither table (NMPC, CMPC).
std::string dialTable(const PlanResponse& r);

}  // namespace drcmpc
