#pragma once
// Where an obstacle can be (docs/robustness.md, "The reachable support"), recomputed: interval
// arithmetic on the forward-Euler bicycle under the obstacle class's limits, every update from the
// intervals at step k,
//
//   px+ = px + Ts [v] [cos th]    py+ = clip(py + Ts [v] [sin th], y)
//   th+ = clip(th +- Ts max|v| tan(steer_max) / L, theta)    v+ = clip(v + Ts [a_min, a_max], v)
//
// each clip's bounds widened to hold the observed state's value.
#include <Eigen/Dense>
#include <vector>

#include "bicycle_oracle.h"  // State

namespace drcmpc::oracle {

// An obstacle class's physical limits (the configuration's obstacle_classes).
struct ClassLimits {
  double v_min = 0.0, v_max = 15.0;  // [m/s]
  double a_min = -4.0, a_max = 4.0;  // [m/s^2]
  double steer_max = 0.5;            // [rad]
  double wheelbase = 2.5;            // [m]
  double theta_min = 0.0, theta_max = 6.283185307179586;
  double y_min = 0.0, y_max = 2.0;  // [m]
};

// The reachable box R_1..R_N of an obstacle observed in `state` under `limits`.
struct Box {
  Eigen::Vector2d lo, hi;
};
std::vector<Box> reachableBoxes(const State& state, const ClassLimits& limits, double dt,
                                int horizon);

}  // namespace drcmpc::oracle
