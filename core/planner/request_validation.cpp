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

// Characters (Unicode code points) of UTF-8 text: the limits are in characters, as documented,
// so that an id in a non-Latin script gets as many as one in ASCII.
std::size_t characters(const std::string& text) {
  std::size_t n = 0;
  for (unsigned char c : text) n += (c & 0xC0) != 0x80;
  return n;
}

// Whether text is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, nothing past
// U+10FFFF). A JSON body always is (its parser refuses anything else); a DDS string is any
// bytes, and the response log, which is JSON, could only record such an id with replacement
// characters, not as it was sent.
bool isUtf8(const std::string& text) {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = s[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t length = 0;
    unsigned char lo = 0x80, hi = 0xBF;  // the second byte's range
    if (c >= 0xC2 && c <= 0xDF) {
      length = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      length = 3;
      if (c == 0xE0) lo = 0xA0;  // overlong
      if (c == 0xED) hi = 0x9F;  // surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      length = 4;
      if (c == 0xF0) lo = 0x90;  // overlong
      if (c == 0xF4) hi = 0x8F;  // past U+10FFFF
    } else {
      return false;
    }
    if (i + length > n || s[i + 1] < lo || s[i + 1] > hi) return false;
    for (std::size_t k = 2; k < length; ++k)
      if ((s[i + k] & 0xC0) != 0x80) return false;
    i += length;
  }
  return true;
}

}  // namespace

// States and inputs may exceed their bounds by this much: a plan's own x(1) satisfies the bounds
// only to the solver's tolerance (theta >= 0 is active whenever the ego drives straight), and a
// closed loop that feeds it back must not be refused. The planner clamps them into the bounds.
constexpr double kBoundTolerance = 1e-6;

std::optional<ValidationError> validateRequest(const PlanRequest& r, const PlannerConfig& c,
                                               const RequestBounds& b) {
  if (!isUtf8(r.request_id)) return ValidationError{"request_id", "is not UTF-8 text"};
  if (characters(r.request_id) > RequestLimits::kMaxRequestIdLength)
    return ValidationError{
        "request_id",
        "is longer than " + std::to_string(RequestLimits::kMaxRequestIdLength) + " characters"};
  for (int k = 0; k < 4; ++k) {
    const std::string f = std::string("ego.") + kStateNames[k];
    if (!std::isfinite(r.ego[k])) return ValidationError{f, "must be a finite number"};
    if ((k == kPx || k == kPy) && std::abs(r.ego[k]) > b.max_position)
      return ValidationError{f, "is " + num(r.ego[k]) + ", beyond the bound of " +
                                    num(b.max_position) + " m (request_bounds.max_position_m)"};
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
    if (!isUtf8(ob.id)) return ValidationError{base + ".id", "is not UTF-8 text"};
    if (characters(ob.id) > L::kMaxObstacleIdLength)
      return ValidationError{
          base + ".id",
          "is longer than " + std::to_string(L::kMaxObstacleIdLength) + " characters"};
    if (!ids.insert(ob.id).second)
      return ValidationError{base + ".id", "'" + ob.id + "' is not unique"};
    for (int k = 0; k < 4; ++k)
      if (!std::isfinite(ob.state[k]))
        return ValidationError{base + "." + kStateNames[k], "must be a finite number"};
    for (int k : {kPx, kPy})
      if (std::abs(ob.state[k] - r.ego[k]) > b.max_obstacle_distance)
        return ValidationError{base + "." + kStateNames[k],
                               "is " + num(ob.state[k]) + ", more than " +
                                   num(b.max_obstacle_distance) + " m from the ego's"};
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
    if (ob.state[kV] > b.max_obstacle_speed)
      return ValidationError{base + ".v", "is " + num(ob.state[kV]) + ", above the limit of " +
                                              num(b.max_obstacle_speed) + " m/s"};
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
      if (!std::isfinite((*r.goal)[k]) || std::abs((*r.goal)[k]) > b.max_position)
        return ValidationError{std::string("goal.") + kStateNames[k],
                               "must be a finite number within " + num(b.max_position) +
                                   " m of the origin (request_bounds.max_position_m)"};
  if (r.d_safe && (!std::isfinite(*r.d_safe) || *r.d_safe <= 0.0 || *r.d_safe > b.max_d_safe))
    return ValidationError{"d_safe", "must be a number in (0, " + num(b.max_d_safe) +
                                         "] [m^2] (request_bounds.max_d_safe_m2)"};
  if (r.alpha && (!std::isfinite(*r.alpha) || *r.alpha < b.min_alpha || *r.alpha >= 1.0))
    return ValidationError{"alpha",
                           "must be in [" + num(b.min_alpha) + ", 1) (request_bounds.min_alpha)"};
  // JSON's epsilon is one value; a DDS sample has both has_epsilon and epsilon_from_model, and a
  // writer that sets both must not have one of them silently ignored.
  if (r.epsilon && r.epsilon_from_model)
    return ValidationError{"epsilon",
                           "is both a number and \"model\" (has_epsilon and epsilon_from_model "
                           "are both set): give one"};
  if (r.epsilon && (!std::isfinite(*r.epsilon) || *r.epsilon < 0.0 || *r.epsilon > b.max_epsilon))
    return ValidationError{"epsilon", "must be a number in [0, " + num(b.max_epsilon) +
                                          "] or \"model\" (request_bounds.max_epsilon)"};
  return std::nullopt;
}

}  // namespace drcmpc
