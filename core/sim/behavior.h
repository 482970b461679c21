#pragma once
// Who the agents are (docs/problem.md section 6). Obstacles:
//   neutral            an MPC to its destination, no collision avoidance
//   cooperative        the same MPC plus collision constraints against the ego predicted at
//                      constant velocity (exactly NMPC from the obstacle's seat)
//   adversarial        no avoidance; keeps its lane and heading and sets
//                      v(t+1) = clip(v(t) + 2 (v_ego(t+1) - v_ego(t)), 0, v_max)
//                      (paper eq:scenario1_velocity)
//   constant_velocity  keeps its speed and heading
// The ego is one of the planners, or the non-reactive ego of data generation (an MPC with no
// collision constraints that follows its lane-change schedule).
#include <string>

namespace drcmpc {

enum class ObstacleBehavior { Neutral, Cooperative, Adversarial, ConstantVelocity };
const char* toString(ObstacleBehavior b);
// Throws std::invalid_argument listing the known names.
ObstacleBehavior obstacleBehaviorFromName(const std::string& name);

}  // namespace drcmpc
