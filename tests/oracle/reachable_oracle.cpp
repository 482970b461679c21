#include "reachable_oracle.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace drcmpc::oracle {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The range of cos (sin) over an interval of angles: the ends, and every extremum inside.
std::pair<double, double> trigRange(double lo, double hi, bool sine) {
  auto f = [&](double t) { return sine ? std::sin(t) : std::cos(t); };
  double a = std::min(f(lo), f(hi)), b = std::max(f(lo), f(hi));
  // Extrema of cos at k pi, of sin at pi/2 + k pi.
  const double offset = sine ? 0.5 * kPi : 0.0;
  for (double k = std::ceil((lo - offset) / kPi); offset + k * kPi <= hi; k += 1.0) {
    const double v = f(offset + k * kPi) > 0 ? 1.0 : -1.0;
    a = std::min(a, v);
    b = std::max(b, v);
  }
  return {a, b};
}

std::pair<double, double> product(std::pair<double, double> x, std::pair<double, double> y) {
  const double c[4] = {x.first * y.first, x.first * y.second, x.second * y.first,
                       x.second * y.second};
  return {*std::min_element(c, c + 4), *std::max_element(c, c + 4)};
}

}  // namespace

std::vector<Box> reachableBoxes(const State& x0, const ClassLimits& lim, double dt, int horizon) {
  // Interval Euler on the bicycle, each bound of py, theta and v widened to hold x0's value.
  double px_lo = x0[0], px_hi = x0[0], py_lo = x0[1], py_hi = x0[1];
  double th_lo = x0[2], th_hi = x0[2], v_lo = x0[3], v_hi = x0[3];
  const double ylo = std::min(lim.y_min, x0[1]), yhi = std::max(lim.y_max, x0[1]);
  const double tlo = std::min(lim.theta_min, x0[2]), thi = std::max(lim.theta_max, x0[2]);
  const double vlo = std::min(lim.v_min, x0[3]), vhi = std::max(lim.v_max, x0[3]);
  std::vector<Box> boxes;
  for (int k = 0; k < horizon; ++k) {
    const auto vx = product({v_lo, v_hi}, trigRange(th_lo, th_hi, false));
    const auto vy = product({v_lo, v_hi}, trigRange(th_lo, th_hi, true));
    const double yaw =
        dt * std::max(std::abs(v_lo), std::abs(v_hi)) * std::tan(lim.steer_max) / lim.wheelbase;
    px_lo += dt * vx.first;
    px_hi += dt * vx.second;
    py_lo = std::clamp(py_lo + dt * vy.first, ylo, yhi);
    py_hi = std::clamp(py_hi + dt * vy.second, ylo, yhi);
    const double nth_lo = std::clamp(th_lo - yaw, tlo, thi),
                 nth_hi = std::clamp(th_hi + yaw, tlo, thi);
    th_lo = nth_lo;
    th_hi = nth_hi;
    const double nv_lo = std::clamp(v_lo + dt * lim.a_min, vlo, vhi),
                 nv_hi = std::clamp(v_hi + dt * lim.a_max, vlo, vhi);
    v_lo = nv_lo;
    v_hi = nv_hi;
    boxes.push_back({{px_lo, py_lo}, {px_hi, py_hi}});
  }
  return boxes;
}

}  // namespace drcmpc::oracle
