#pragma once
// Names of the planner's enumerations, in one place: plan statuses and planner kinds (declared
// with their types in plan_types.h and planner.h), DRCMPC's warm-start modes, and the kinds of
// attempt the solve ladder makes (core/planner/solve_ladder.h).
#include "core/planner/plan_types.h"
#include "core/planner/planner.h"
#include "core/planner/planner_config.h"

namespace drcmpc {

// The rungs of the solve ladder, in the order they can occur.
enum class AttemptKind {
  Cold,                   // the hard problem from the u_prev rollout
  Warm,                   // the hard problem from the shifted previous solution
  WarmRetry,              // DRCMPC (cold mode): the failed cold solve retried from the previous one
  WidenedRadius,          // DRCMPC: re-solved from its solution with radii widened at the solution
  WidenedRadiusCold,      // the same radii, from a cold start, when that re-solve failed
  Soft,                   // the L1-softened problem, cold
  SoftWarm,               // the L1-softened problem from its own shifted previous solution
  SoftWidenedRadius,      // DRCMPC: the soft problem re-solved with radii widened at its solution
  SoftWidenedRadiusCold,  // the same, from a cold start
  Braking,                // no solve: the braking plan
};
const char* toString(AttemptKind k);

}  // namespace drcmpc
