#pragma once
// Kinematic bicycle, rear-axle reference, forward Euler (paper eq:bicycle_model).
//
//   px+ = px + Ts * v * cos(theta)
//   py+ = py + Ts * v * sin(theta)
//   th+ = theta + Ts * v * tan(delta) / L
//   v+  = v + Ts * a
//
// State x = [px, py, theta, v] ([m], [m], [rad], [m/s]); input u = [a, delta] ([m/s^2], [rad]).
// Exact first and second derivatives are provided for the OCP's dynamics constraints: the
// Jacobian is taken w.r.t. y = [x; u] (6 entries), and the Hessian of each output component
// f_k w.r.t. y is 6x6.
#include <Eigen/Dense>
#include <array>

namespace drcmpc {

using State = Eigen::Vector4d;    // [px, py, theta, v]
using Control = Eigen::Vector2d;  // [a, delta]

enum StateIndex { kPx = 0, kPy = 1, kTheta = 2, kV = 3 };
enum ControlIndex { kAccel = 0, kSteer = 1 };

struct BicycleModel {
  double wheelbase = 2.5;  // L [m]; the paper gives none
  double dt = 0.1;         // Ts [s]

  State step(const State& x, const Control& u) const;
  // d f / d [x; u]  (4 x 6)
  Eigen::Matrix<double, 4, 6> jacobian(const State& x, const Control& u) const;
  // sum_k weights_k * d^2 f_k / d[x;u]^2  (6 x 6, symmetric): the dynamics block of the
  // Lagrangian's Hessian needs exactly this weighted sum.
  Eigen::Matrix<double, 6, 6> weightedHessian(const State& x, const Control& u,
                                              const Eigen::Vector4d& weights) const;
};

}  // namespace drcmpc
