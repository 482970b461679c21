#include "core/planner/plan_check.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace drcmpc {
namespace {

const char* const kStateNames[] = {"px", "py", "theta", "v"};
const char* const kControlNames[] = {"a", "delta"};

PlanVerdict fail(const std::string& why) { return {false, why}; }

std::string num(double v) {
  std::ostringstream s;
  s.precision(3);
  s << v;
  return s.str();
}

PlanVerdict checkDynamics(const PlanResponse& plan, const PlanRules& rules) {
  Eigen::Vector4d x_move;
  Eigen::Vector2d u_move;
  for (int j = 0; j < 4; ++j) x_move[j] = boundMove(rules.state_box.lo[j], rules.state_box.hi[j]);
  for (int j = 0; j < 2; ++j)
    u_move[j] = boundMove(rules.control_box.lo[j], rules.control_box.hi[j]);
  for (size_t k = 0; k < plan.controls.size(); ++k) {
    const State next = rules.model.step(plan.states[k], plan.controls[k]);
    const Eigen::Vector4d gap = (plan.states[k + 1] - next).cwiseAbs();
    // x(k+1) and u(k) may have moved, and x(k) unless it is x(0) (a parameter).
    Eigen::Matrix<double, 6, 1> moves;
    moves << (k == 0 ? Eigen::Vector4d::Zero() : x_move), u_move;
    const Eigen::Vector4d allowed =
        Eigen::Vector4d::Constant(rules.tolerance) + x_move +
        rules.model.jacobian(plan.states[k], plan.controls[k]).cwiseAbs() * moves;
    const Eigen::Vector4d excess = gap - allowed;
    Eigen::Index j = 0;
    const double worst = excess.allFinite() ? excess.maxCoeff(&j) : std::nan("");
    if (!(worst <= 0.0))
      return fail("dynamics: x(" + std::to_string(k + 1) + ")." + kStateNames[j] + " is " +
                  num(gap[j]) + " off the model's step from x(" + std::to_string(k) +
                  ") (allowed " + num(allowed[j]) + ")");
  }
  return {};
}

PlanVerdict checkBounds(const PlanResponse& plan, const PlanRules& rules) {
  const double tol = rules.tolerance;
  for (size_t k = 0; k < plan.controls.size(); ++k)
    for (int j = 0; j < 2; ++j) {
      const double u = plan.controls[k][j];
      if (!(u >= rules.control_box.lo[j] - tol && u <= rules.control_box.hi[j] + tol))
        return fail("bounds: u(" + std::to_string(k) + ")." + kControlNames[j] + " = " + num(u) +
                    " outside [" + num(rules.control_box.lo[j]) + ", " +
                    num(rules.control_box.hi[j]) + "]");
    }
  for (size_t k = 1; k < plan.states.size(); ++k)
    for (int j = 0; j < 4; ++j) {
      const double x = plan.states[k][j];
      if (!(x >= rules.state_box.lo[j] - tol && x <= rules.state_box.hi[j] + tol))
        return fail("bounds: x(" + std::to_string(k) + ")." + kStateNames[j] + " = " + num(x) +
                    " outside [" + num(rules.state_box.lo[j]) + ", " + num(rules.state_box.hi[j]) +
                    "]");
    }
  return {};
}

PlanVerdict checkPointSafety(const PlanRules& rules) {
  const Eigen::MatrixXd& e = rules.safety_excess;
  const bool allowance = rules.safety_allowance.size() == e.size();
  for (Eigen::Index o = 0; o < e.rows(); ++o)
    for (Eigen::Index i = 0; i < e.cols(); ++i)
      if (!(e(o, i) <= rules.tolerance + (allowance ? rules.safety_allowance(o, i) : 0.0)))
        return fail("safety: obstacle " + std::to_string(o) + " step " + std::to_string(i + 1) +
                    " is " + num(e(o, i)) + " m^2 inside d_safe");
  return {};
}

PlanVerdict checkDrBounds(const PlanResponse& plan, const PlanRules& rules, size_t horizon) {
  if (plan.risk.size() != static_cast<size_t>(rules.dr_obstacles))
    return fail("safety: " + std::to_string(plan.risk.size()) + " rows of DR bounds for " +
                std::to_string(rules.dr_obstacles) + " obstacles");
  for (size_t o = 0; o < plan.risk.size(); ++o) {
    if (plan.risk[o].size() != horizon)
      return fail("safety: obstacle " + std::to_string(o) + " has " +
                  std::to_string(plan.risk[o].size()) + " DR bounds for " +
                  std::to_string(horizon) + " steps");
    for (size_t i = 0; i < horizon; ++i) {
      const double b = plan.risk[o][i];
      const std::string where =
          "safety: obstacle " + std::to_string(o) + " step " + std::to_string(i + 1);
      if (std::isinf(b) && b < 0) {
        if (rules.dr_vacuous_allowed) continue;
        return fail(where + ": DR bound is -inf (the MMD ball holds no distribution)");
      }
      const double allowance =
          rules.dr_allowance.size() == 0
              ? 0.0
              : rules.dr_allowance(static_cast<Eigen::Index>(o), static_cast<Eigen::Index>(i));
      if (!std::isfinite(b) || !(b <= kDrBoundLimit + allowance))
        return fail(where + ": DR bound " + num(b) + " m^2 above " +
                    num(kDrBoundLimit + allowance));
    }
  }
  return {};
}

}  // namespace

double boundMove(double lo, double hi) {
  // Ipopt treats |b| >= 1e19 as no bound (nlp_lower/upper_bound_inf).
  double m = 0.0;
  if (std::abs(lo) < 1e19) m = std::max(m, kIpoptBoundRelaxFactor * std::max(1.0, std::abs(lo)));
  if (std::abs(hi) < 1e19) m = std::max(m, kIpoptBoundRelaxFactor * std::max(1.0, std::abs(hi)));
  return m;
}

PlanVerdict verifyPlan(const PlanResponse& plan, const PlanRules& rules) {
  if (plan.controls.empty() || plan.states.size() != plan.controls.size() + 1)
    return fail("shape: " + std::to_string(plan.controls.size()) + " controls and " +
                std::to_string(plan.states.size()) + " states");
  if (!plan.states[0].allFinite()) return fail("x(0) is not finite");
  for (auto check : {checkDynamics, checkBounds}) {
    PlanVerdict v = check(plan, rules);
    if (!v.passed) return v;
  }
  if (PlanVerdict v = checkPointSafety(rules); !v.passed) return v;
  if (rules.dr) return checkDrBounds(plan, rules, plan.controls.size());
  return {};
}

}  // namespace drcmpc
