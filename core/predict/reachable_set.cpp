#include "core/predict/reachable_set.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace drcmpc {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Interval {
  double lo, hi;
};

Interval operator*(const Interval& a, const Interval& b) {
  const double p[4] = {a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi};
  return {*std::min_element(p, p + 4), *std::max_element(p, p + 4)};
}

// Whether [lo, hi] contains x0 + 2 pi k for some integer k.
bool containsPeriodic(const Interval& t, double x0) {
  const double k = std::ceil((t.lo - x0) / (2 * kPi));
  return x0 + 2 * kPi * k <= t.hi;
}

Interval cosOf(const Interval& t) {
  double lo = std::min(std::cos(t.lo), std::cos(t.hi)),
         hi = std::max(std::cos(t.lo), std::cos(t.hi));
  if (containsPeriodic(t, 0.0)) hi = 1.0;
  if (containsPeriodic(t, kPi)) lo = -1.0;
  return {lo, hi};
}

Interval sinOf(const Interval& t) {
  double lo = std::min(std::sin(t.lo), std::sin(t.hi)),
         hi = std::max(std::sin(t.lo), std::sin(t.hi));
  if (containsPeriodic(t, 0.5 * kPi)) hi = 1.0;
  if (containsPeriodic(t, -0.5 * kPi)) lo = -1.0;
  return {lo, hi};
}

// The interval clipped to [lo, hi] widened to include x0 (a state starts wherever it is).
Interval clip(Interval x, double lo, double hi, double x0) {
  lo = std::min(lo, x0);
  hi = std::max(hi, x0);
  x.lo = std::clamp(x.lo, lo, hi);
  x.hi = std::clamp(x.hi, lo, hi);
  return x;
}

}  // namespace

std::map<std::string, ObstacleLimits> defaultObstacleClasses() {
  ObstacleLimits car;
  car.a_min = -4.0;
  car.a_max = 4.0;
  return {{"vehicle", ObstacleLimits{}}, {"car", car}};
}

std::string ObstacleLimits::validate() const {
  // "<field>: <what is wrong>", one field each.
  auto finite = [](double v) { return std::isfinite(v); };
  if (!finite(v_min) || v_min < 0) return "v_min: must be finite and >= 0";
  if (!finite(v_max) || v_max < v_min) return "v_max: must be finite and >= v_min";
  if (!finite(a_min) || a_min > 0) return "a_min: must be finite and <= 0";
  if (!finite(a_max) || a_max < 0) return "a_max: must be finite and >= 0";
  if (!finite(steer_max) || steer_max < 0 || steer_max >= 0.5 * kPi)
    return "steer_max: must lie in [0, pi/2)";
  if (!finite(wheelbase) || wheelbase <= 0) return "wheelbase: must be finite and > 0";
  if (!finite(theta_min)) return "theta_min: must be finite";
  if (!finite(theta_max) || theta_max < theta_min)
    return "theta_max: must be finite and >= theta_min";
  if (!finite(y_min)) return "y_min: must be finite";
  if (!finite(y_max) || y_max < y_min) return "y_max: must be finite and >= y_min";
  return "";
}

std::vector<PositionBox> reachableBoxes(const State& x0, const ObstacleLimits& lim, double dt,
                                        int horizon) {
  if (const std::string e = lim.validate(); !e.empty())
    throw std::invalid_argument("obstacle limits: " + e);
  if (!(dt > 0) || !std::isfinite(dt))
    throw std::invalid_argument("reachableBoxes: dt must be > 0");
  if (horizon < 1) throw std::invalid_argument("reachableBoxes: horizon must be >= 1");
  if (!x0.allFinite()) throw std::invalid_argument("reachableBoxes: the state must be finite");
  Interval px{x0[kPx], x0[kPx]}, py{x0[kPy], x0[kPy]}, th{x0[kTheta], x0[kTheta]},
      v{x0[kV], x0[kV]};
  const double turn = std::tan(lim.steer_max) / lim.wheelbase;  // yaw rate per unit speed
  std::vector<PositionBox> boxes;
  boxes.reserve(static_cast<size_t>(horizon));
  for (int k = 0; k < horizon; ++k) {
    // One Euler step of core/model/bicycle.h on intervals, every update from the states at k.
    const Interval dx = Interval{dt, dt} * v * cosOf(th), dy = Interval{dt, dt} * v * sinOf(th);
    const double yaw = dt * std::max(std::abs(v.lo), std::abs(v.hi)) * turn;
    const Interval next_px{px.lo + dx.lo, px.hi + dx.hi};
    const Interval next_py = clip({py.lo + dy.lo, py.hi + dy.hi}, lim.y_min, lim.y_max, x0[kPy]);
    const Interval next_th =
        clip({th.lo - yaw, th.hi + yaw}, lim.theta_min, lim.theta_max, x0[kTheta]);
    const Interval next_v =
        clip({v.lo + dt * lim.a_min, v.hi + dt * lim.a_max}, lim.v_min, lim.v_max, x0[kV]);
    px = next_px;
    py = next_py;
    th = next_th;
    v = next_v;
    boxes.push_back({{px.lo, py.lo}, {px.hi, py.hi}});
  }
  return boxes;
}

}  // namespace drcmpc
