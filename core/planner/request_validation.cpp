#include "core/planner/request_validation.h"

#include <cmath>
#include <set>

namespace drcmpc {
namespace {

const char* kStateNames[] = {"px", "py", "theta", "v"};
const char* kControlNames[] = {"a", "delta"};

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

// States and inputs may exceed their bounds by this much: a plan's own x(1) satisfies the bounds
// only to the solver's tolerance (theta >= 0 is active whenever the ego drives straight), and a
// closed loop that feeds it back must not be refused. The planner clamps them into the bounds.
constexpr double kBoundTolerance = 1e-6;

std::optional<ValidationError> validateRequest(const PlanRequest& r, const PlannerConfig& c) {
  if (r.request_id.size() > RequestLimits::kMaxRequestIdLength)
    return ValidationError{
        "request_id",
        "is longer than " + std::to_string(RequestLimits::kMaxRequestIdLength) + " characters"};
  for (int k = 0; k < 4; ++k) {
    const std::string f = std::string("ego.") + kStateNames[k];
    if (!std::isfinite(r.ego[k])) return ValidationError{f, "must be a finite number"};
    if (r.ego[k] < c.state_bounds.lo[k] - kBoundTolerance ||
        r.ego[k] > c.state_bounds.hi[k] + kBoundTolerance)
      return ValidationError{f, "is " + num(r.ego[k]) + ", outside the state bounds [" +
                                    num(c.state_bounds.lo[k]) + ", " + num(c.state_bounds.hi[k]) +
                                    "]"};
  }
  for (int k = 0; k < 2; ++k) {
    const std::string f = std::string("u_prev.") + kControlNames[k];
    if (!std::isfinite(r.u_prev[k])) return ValidationError{f, "must be a finite number"};
    if (r.u_prev[k] < c.control_bounds.lo[k] - kBoundTolerance ||
        r.u_prev[k] > c.control_bounds.hi[k] + kBoundTolerance)
      return ValidationError{f, "is " + num(r.u_prev[k]) + ", outside the input bounds [" +
                                    num(c.control_bounds.lo[k]) + ", " +
                                    num(c.control_bounds.hi[k]) + "]"};
  }
  if (static_cast<int>(r.obstacles.size()) > c.max_obstacles)
    return ValidationError{"obstacles", "has " + std::to_string(r.obstacles.size()) +
                                            " entries, at most " + std::to_string(c.max_obstacles) +
                                            " are allowed"};
  std::set<std::string> ids;
  using L = RequestLimits;
  for (size_t o = 0; o < r.obstacles.size(); ++o) {
    const std::string base = "obstacles[" + std::to_string(o) + "]";
    const ObstacleObservation& ob = r.obstacles[o];
    if (ob.id.empty()) return ValidationError{base + ".id", "must not be empty"};
    if (ob.id.size() > L::kMaxObstacleIdLength)
      return ValidationError{
          base + ".id",
          "is longer than " + std::to_string(L::kMaxObstacleIdLength) + " characters"};
    if (!ids.insert(ob.id).second)
      return ValidationError{base + ".id", "'" + ob.id + "' is not unique"};
    for (int k = 0; k < 4; ++k)
      if (!std::isfinite(ob.state[k]))
        return ValidationError{base + "." + kStateNames[k], "must be a finite number"};
    for (int k : {kPx, kPy})
      if (std::abs(ob.state[k] - r.ego[k]) > L::kMaxObstacleDistance)
        return ValidationError{base + "." + kStateNames[k],
                               "is " + num(ob.state[k]) + ", more than " +
                                   num(L::kMaxObstacleDistance) + " m from the ego's"};
    if (std::abs(ob.state[kTheta]) > L::kMaxHeading)
      return ValidationError{base + ".theta", "must be within [-4 pi, 4 pi] rad"};
    if (ob.state[kV] < 0.0)
      return ValidationError{base + ".v", "must be >= 0 (reversing is not modelled)"};
    if (!ob.obstacle_class.empty() && !c.obstacle_classes.count(ob.obstacle_class)) {
      std::string declared;
      for (const auto& entry : c.obstacle_classes)
        declared += (declared.empty() ? "" : ", ") + entry.first;
      return ValidationError{base + ".class", "'" + ob.obstacle_class.substr(0, 64) +
                                                  "' is not a declared class (" + declared + ")"};
    }
    if (ob.state[kV] > L::kMaxObstacleSpeed)
      return ValidationError{base + ".v", "is " + num(ob.state[kV]) + ", above the limit of " +
                                              num(L::kMaxObstacleSpeed) + " m/s"};
  }
  if (r.v_ref && (!std::isfinite(*r.v_ref) || *r.v_ref < c.state_bounds.lo[kV] ||
                  *r.v_ref > c.state_bounds.hi[kV]))
    return ValidationError{"v_ref", "must be a finite speed within the state bounds [" +
                                        num(c.state_bounds.lo[kV]) + ", " +
                                        num(c.state_bounds.hi[kV]) + "]"};
  if (r.y_ref && (!std::isfinite(*r.y_ref) || *r.y_ref < c.state_bounds.lo[kPy] ||
                  *r.y_ref > c.state_bounds.hi[kPy]))
    return ValidationError{"y_ref", "must be a finite lateral position within the state bounds [" +
                                        num(c.state_bounds.lo[kPy]) + ", " +
                                        num(c.state_bounds.hi[kPy]) + "]"};
  if (r.goal)
    for (int k = 0; k < 2; ++k)
      if (!std::isfinite((*r.goal)[k]))
        return ValidationError{std::string("goal.") + kStateNames[k], "must be a finite number"};
  if (r.d_safe && (!std::isfinite(*r.d_safe) || *r.d_safe <= 0.0))
    return ValidationError{"d_safe", "must be a finite number > 0 [m^2]"};
  if (r.alpha && (!std::isfinite(*r.alpha) || *r.alpha <= 0.0 || *r.alpha >= 1.0))
    return ValidationError{"alpha", "must be in the open interval (0, 1)"};
  if (r.epsilon && (!std::isfinite(*r.epsilon) || *r.epsilon < 0.0))
    return ValidationError{"epsilon", "must be a finite number >= 0 or \"model\""};
  return std::nullopt;
}

}  // namespace drcmpc
