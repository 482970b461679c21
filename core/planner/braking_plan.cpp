#include "core/planner/braking_plan.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "core/planner/plan_status.h"
#include "core/predict/context.h"

namespace drcmpc {

void brakingPlan(const PlannerConfig& c, const State& x0, std::vector<Control>& controls,
                 std::vector<State>& states) {
  controls.clear();
  states.assign(1, x0);
  for (int k = 0; k < c.horizon; ++k) {
    const State& x = states.back();
    // Stop exactly at v = 0 rather than integrating into reverse.
    const double a = std::max(c.control_bounds.lo[kAccel], -x[kV] / c.model.dt);
    // Straighten the wheels' heading onto the road axis (theta -> 0 mod 2 pi) while braking:
    // with straight wheels a car heading outwards keeps drifting, and with theta >= 0
    // (docs/problem.md section 2.2) a plan that has crossed py's bound can never come back, so
    // every later problem would be infeasible. The steering reaches theta = 0 in one step when it
    // can (no overshoot below the bound) and saturates otherwise.
    const double heading =
        x[kTheta] > std::numbers::pi ? x[kTheta] - 2.0 * std::numbers::pi : x[kTheta];
    double delta = 0.0;
    if (x[kV] > 0.0)
      delta = std::clamp(std::atan(-heading * c.model.wheelbase / (x[kV] * c.model.dt)),
                         c.control_bounds.lo[kSteer], c.control_bounds.hi[kSteer]);
    const Control u(a, delta);
    controls.push_back(u);
    states.push_back(c.model.step(x, u));
  }
}

void brake(const PlannerConfig& c, const PlanRequest& r, FallbackCause cause, PlanResponse& out) {
  const auto t0 = std::chrono::steady_clock::now();
  out.clearSolution();
  brakingPlan(c, r.ego, out.controls, out.states);
  for (const ObstacleObservation& ob : r.obstacles) {
    ObstaclePrediction pred{ob.id, "constant_velocity", {}, {}};
    for (int i = 1; i <= c.horizon; ++i)
      pred.predicted.push_back(constantVelocityPosition(ob.state, i, c.model.dt));
    out.obstacles.push_back(std::move(pred));
  }
  out.status = PlanStatus::Fallback;
  out.fallback_cause = cause;
  out.message += "braking plan";
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out.attempts.push_back({toString(AttemptKind::Braking), "ok", 0, ms});
}

}  // namespace drcmpc
