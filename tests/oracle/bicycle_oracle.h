#pragma once
// The oracle's own kinematic bicycle (docs/problem.md section 2.1), rear-axle reference, one
// forward-Euler step of Ts per control:
//
//   px+ = px + Ts v cos(theta)     py+ = py + Ts v sin(theta)
//   th+ = theta + Ts v tan(delta) / L     v+ = v + Ts a
#include <Eigen/Dense>
#include <vector>

namespace drcmpc::oracle {

// The plain vectors of a plan (the same types as the planner's State and Control).
using State = Eigen::Vector4d;    // [px, py, theta, v]
using Control = Eigen::Vector2d;  // [a, delta]

// The oracle's Euler bicycle: x(0..N) from x0 under u(0..N-1).
std::vector<State> resimulate(const State& x0, const std::vector<Control>& controls, double dt,
                              double wheelbase);

}  // namespace drcmpc::oracle
