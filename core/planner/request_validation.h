#pragma once
// Checks a plan request before any solve, so that a bad request gets a clear message naming the
// field and never reaches the solver.
#include <optional>
#include <string>

#include "core/planner/plan_types.h"
#include "core/planner/planner_config.h"

namespace drcmpc {

struct ValidationError {
  std::string field;    // e.g. "obstacles[2].px"
  std::string message;  // e.g. "must be a finite number"
};

// Checks everything a planner of any kind needs; planner-specific checks (a model, its
// per-step epsilon) are the planner's.
std::optional<ValidationError> validateRequest(const PlanRequest& request,
                                               const PlannerConfig& config);

}  // namespace drcmpc
