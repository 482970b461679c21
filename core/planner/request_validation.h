#pragma once
// Checks a plan request before any solve, so that a bad request gets a clear message naming the
// field and never reaches the solver.
#include <cstddef>
#include <optional>
#include <string>

#include "core/planner/plan_types.h"
#include "core/planner/planner_config.h"

namespace drcmpc {

struct ValidationError {
  std::string field;    // e.g. "obstacles[2].px"
  std::string message;  // e.g. "must be a finite number"
};

// Limits on what a request may carry (docs/api.md "Limits"), whatever the planner configuration:
// obstacles are things on a road near the ego, and strings are names, not payloads (each is
// kept in the response log and echoed in the answer).
struct RequestLimits {
  static constexpr double kMaxObstacleDistance = 1e4;  // [m] |obstacle.px - ego.px|, same for py
  static constexpr double kMaxObstacleSpeed = 100.0;   // [m/s] obstacle v in [0, this]
  static constexpr double kMaxHeading = 4.0 * 3.14159265358979323846;  // [rad] |theta|
  static constexpr std::size_t kMaxRequestIdLength = 256;
  static constexpr std::size_t kMaxObstacleIdLength = 64;
  static constexpr std::size_t kMaxPlannerNameLength = 32;
};

// Checks everything a planner of any kind needs; planner-specific checks (a model, its
// per-step epsilon) are the planner's.
std::optional<ValidationError> validateRequest(const PlanRequest& request,
                                               const PlannerConfig& config);

}  // namespace drcmpc
