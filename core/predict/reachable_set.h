#pragma once
// Where an obstacle can physically be: an outer approximation R_i of the positions it can reach
// from its observed state within i steps, under declared limits (docs/robustness.md).
//
// The obstacle is the planner's own model, a kinematic bicycle under forward Euler
// (core/model/bicycle.h), with speed, acceleration, steering, heading and lateral (road)
// bounds. The boxes come from interval arithmetic on that recursion: every state interval holds
// every state the limits allow, so each box R_i contains every reachable position (an outer
// approximation: conservative, never optimistic). Intervals lose the coupling between speed and
// heading, so the boxes are larger than the true reachable sets, most of all laterally.
#include <Eigen/Dense>
#include <map>
#include <string>
#include <vector>

#include "core/model/bicycle.h"

namespace drcmpc {

// Physical limits of one obstacle class. The defaults ("vehicle") hold every behaviour the
// simulator gives an obstacle (core/sim/simulator.cpp): neutral and cooperative obstacles are
// MPCs within the planner's control box (|a| <= 4 m/s^2, |delta| <= 0.5 rad) and state box
// (0 <= py <= 2 m, theta >= 0, 0 <= v <= 15 m/s); an adversarial obstacle keeps lane and heading
// and changes its speed by twice the ego's change per step, so by up to 2 x 4 m/s^2: the default
// acceleration bound is that, +-8 m/s^2. defaultObstacleClasses() also declares "car", an
// ordinary car's limits (|a| <= 4 m/s^2, the neutral and cooperative obstacles'), so that an
// obstacle declared as a car is not treated as an 8 m/s^2 adversary.
struct ObstacleLimits {
  double v_min = 0.0, v_max = 15.0;      // [m/s]
  double a_min = -8.0, a_max = 8.0;      // [m/s^2]
  double steer_max = 0.5;                // [rad], |delta| <= steer_max
  double wheelbase = 2.5;                // [m]
  double theta_min = 0.0;                // [rad]
  double theta_max = 6.283185307179586;  // [rad]
  double y_min = 0.0, y_max = 2.0;       // [m] the road's lateral bounds
  // Empty when valid; otherwise names the first wrong field.
  std::string validate() const;
};

// The declared classes by default: "vehicle" (the limits above, every simulated behaviour) and
// "car" (|a| <= 4 m/s^2).
std::map<std::string, ObstacleLimits> defaultObstacleClasses();

struct PositionBox {
  Eigen::Vector2d lo, hi;  // [px, py]
  bool contains(const Eigen::Vector2d& p, double tolerance = 0.0) const {
    return (p.array() >= lo.array() - tolerance).all() &&
           (p.array() <= hi.array() + tolerance).all();
  }
  // The point of the box nearest to p.
  Eigen::Vector2d nearest(const Eigen::Vector2d& p) const { return p.cwiseMax(lo).cwiseMin(hi); }
};

// R_1..R_horizon for an obstacle observed in `state` (a state outside the limits is admitted as
// it is: each bound is widened to include it, as the simulator's obstacles start wherever the
// scenario puts them). Throws std::invalid_argument on invalid limits, dt or horizon.
std::vector<PositionBox> reachableBoxes(const State& state, const ObstacleLimits& limits, double dt,
                                        int horizon);

}  // namespace drcmpc
