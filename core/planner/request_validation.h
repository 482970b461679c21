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
  // [m] |px| and |py| of the ego, a goal and predicted positions: at 1e19 an obstacle 10 m
  // ahead has the same double value as the ego and the plan never moves; at 1e6 positions are
  // still resolved to 1e-10 m.
  static constexpr double kMaxPosition = 1e6;
  static constexpr double kMaxObstacleDistance = 1e4;  // [m] |obstacle.px - ego.px|, same for py
  static constexpr double kMaxObstacleSpeed = 100.0;   // [m/s] obstacle v in [0, this]
  static constexpr double kMaxHeading = 4.0 * 3.14159265358979323846;  // [rad] |theta|
  // Risk parameters a request may override: beyond these the planner can only fall back (a
  // radius of 1e308 or an alpha of 1e-308 has no feasible plan), so they are refused instead.
  static constexpr double kMaxEpsilon = 1e3;  // Wasserstein radius
  static constexpr double kMaxDSafe = 1e4;    // [m^2] squared safety distance (100 m)
  static constexpr double kMinAlpha = 1e-9;   // risk level; alpha < 1 as well
  static constexpr std::size_t kMaxRequestIdLength = 256;
  static constexpr std::size_t kMaxObstacleIdLength = 64;
  static constexpr std::size_t kMaxPlannerNameLength = 32;
};

// The physical bounds as an operator's settings (the service's "request_bounds"): each may be
// tighter than RequestLimits' built-in value, never looser.
struct RequestBounds {
  double max_position = RequestLimits::kMaxPosition;
  double max_obstacle_distance = RequestLimits::kMaxObstacleDistance;
  double max_obstacle_speed = RequestLimits::kMaxObstacleSpeed;
  double max_epsilon = RequestLimits::kMaxEpsilon;
  double max_d_safe = RequestLimits::kMaxDSafe;
  double min_alpha = RequestLimits::kMinAlpha;
};

// Checks everything a planner of any kind needs; planner-specific checks (a model, its
// per-step epsilon) are the planner's.
std::optional<ValidationError> validateRequest(const PlanRequest& request,
                                               const PlannerConfig& config,
                                               const RequestBounds& bounds = {});

}  // namespace drcmpc
