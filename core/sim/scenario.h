#pragma once
// A simulated world (docs/problem.md section 7): ego and obstacles at t = 0, their targets and, for
// data generation and Monte Carlo runs, how the initial conditions are randomised per episode.
// Files in config/scenarios/ map onto this struct one to one (io/scenario_json.h). Units: SI.
#include <Eigen/Dense>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/model/bicycle.h"
#include "core/sim/behavior.h"

namespace drcmpc {

// A random number: fixed, uniform on [lo, hi], or normal(mean, std) clipped to [lo, hi].
struct Distribution {
  enum class Kind { Fixed, Uniform, Normal };
  Kind kind = Kind::Fixed;
  double value = 0.0;               // Fixed
  double mean = 0.0, stddev = 0.0;  // Normal
  double lo = -1e300, hi = 1e300;   // Uniform bounds; clip bounds of Normal
  double sample(std::mt19937_64& rng) const;
  static Distribution fixed(double v) { return {Kind::Fixed, v}; }
};

struct LaneChange {
  double t = 0.0;      // [s] from the episode start
  double y_ref = 1.5;  // [m] the new lateral target
};

struct EgoSpec {
  State initial{0.0, 0.5, 0.0, 10.0};
  double v_ref = 15.0;  // [m/s]
  double y_ref = 0.5;   // [m] lateral target at t = 0 (the non-reactive ego follows it)
  std::vector<LaneChange> lane_changes;  // non-reactive ego only: when its lateral target moves
};

struct ObstacleSpec {
  std::string id = "obstacle-1";
  State initial{10.0, 0.5, 0.0, 1.0};
  Eigen::Vector2d goal{400.0, 0.5};  // [m] the MPC behaviours' destination
  double v_max = 15.0;               // [m/s]
  ObstacleBehavior behavior = ObstacleBehavior::Neutral;
};

// Obstacle MPC weights (docs/problem.md section 6): w_x (px - x_goal)^2 + w_y (py - y_goal)^2 at N,
// R2 as the ego's.
struct ObstacleMpcWeights {
  double goal_x = 0.01;
  double goal_y = 1.0;
};

// Standard deviations of the Gaussian noise on what each agent observes of the others (0: exact).
struct ObservationNoise {
  double position = 0.0;  // [m]
  double heading = 0.0;   // [rad]
  double speed = 0.0;     // [m/s]
  bool any() const { return position > 0.0 || heading > 0.0 || speed > 0.0; }
};

// Per-episode randomisation (data generation Cases I and II, Monte Carlo). Absent entries keep
// the scenario's value.
struct EgoRandomization {
  std::optional<Distribution> v;      // initial speed
  std::optional<Distribution> v_ref;  // target speed
  double lane_change_probability = 0.0;
  Distribution lane_change_t = Distribution::fixed(2.0);  // [s]
  // The target lane is the other lane: y_ref' = lane_sum - y_ref (0.5 <-> 1.5 with lane_sum 2).
  double lane_sum = 2.0;
};
struct ObstacleRandomization {
  std::optional<Distribution> px;
  std::optional<Distribution> v;
};
struct Randomization {
  EgoRandomization ego;
  std::vector<ObstacleRandomization> obstacles;  // by obstacle index; fewer entries: fixed
  bool empty() const;
};

struct Scenario {
  std::string name = "scenario";
  std::string description;
  int steps = 80;       // episode length (8 s at Ts = 0.1)
  double d_safe = 0.5;  // [m^2] squared safety distance the ego plans and is judged with
  EgoSpec ego;
  std::vector<ObstacleSpec> obstacles;
  ObstacleMpcWeights obstacle_mpc;
  ObservationNoise noise;
  Randomization randomize;

  // Throws std::invalid_argument("field: reason") on the first problem (e.g. "obstacles[1].id:
  // 'a' is not unique").
  void validate() const;
};

// The scenario with its randomised quantities drawn from rng (randomize is cleared).
Scenario sampleScenario(const Scenario& s, std::mt19937_64& rng);

}  // namespace drcmpc
