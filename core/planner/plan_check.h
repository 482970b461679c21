#pragma once
// What a plan must satisfy before the planner calls it solved or solved_soft, checked on the
// returned values themselves rather than trusted from the solver's termination test (Ipopt's
// "solved to acceptable level" used to allow a 1e-2 constraint violation):
//
//   dynamics   each returned control, simulated through the model from the returned state,
//              gives the next returned state: |x(k+1) - f(x(k), u(k))|_inf <= tolerance
//   bounds     every control and state x(1..N) within its box, widened by tolerance
//   safety     NMPC, CMPC: every point safety row (value minus bound) <= tolerance
//              DRCMPC: every exact certified bound (PlanResponse::risk) finite and
//              <= kDrBoundLimit + allowance (0 for a hard plan; slack / alpha for a soft one)
//
// Ipopt relaxes every finite bound b by bound_relax_factor max(1, |b|) while it solves and
// then moves its solution back inside the original bounds (honor_original_bounds): a variable at
// its bound moves by up to that much after the constraint rows were last evaluated (observed:
// 1.5e-7 in v at v = 15, 2e-8 in py at py = 2). The check allows each row exactly what such
// moves can change it by, on top of `tolerance`: for dynamics through the model's Jacobian,
// for point safety rows through their gradient (safety_allowance, from the planner).
//
// Everything is plain data, so tests can hand it a tampered plan.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "core/model/bicycle.h"
#include "core/planner/plan_types.h"
#include "core/planner/planner_config.h"

namespace drcmpc {

// [m^2] The most a certified DR-CVaR bound may be in a returned plan: the certificate solver's
// accuracy plus the outer solver's constraint tolerance, scaled by 1 / alpha, stay far below it.
inline constexpr double kDrBoundLimit = 1e-6;

// Ipopt's default bound_relax_factor (core/solver/ipopt_solver.cpp keeps it).
inline constexpr double kIpoptBoundRelaxFactor = 1e-8;
// How far Ipopt's return into the box [lo, hi] can move a variable (0 for a free one).
double boundMove(double lo, double hi);

struct PlanRules {
  BicycleModel model;
  StateBox state_box;  // the request's box (requestStateBox: py widened to py(1))
  ControlBox control_box;
  double tolerance = 1e-8;  // SolverOptions::constraint_tolerance
  // NMPC, CMPC: per obstacle (row) and step (column), the safety row's value minus its bound,
  // and how much the bound moves of the plan's variables can change it (empty: nothing).
  Eigen::MatrixXd safety_excess;
  Eigen::MatrixXd safety_allowance;
  // DRCMPC: check the plan's risk matrix (one row of N bounds per obstacle).
  bool dr = false;
  int dr_obstacles = 0;
  // DRCMPC, per obstacle and step: how far above kDrBoundLimit the bound may be (soft plans:
  // slack / alpha). Empty: nowhere.
  Eigen::MatrixXd dr_allowance;
  // DRCMPC with the paper's radius as given (dr_radius_reaches_distributions off): a step whose
  // MMD ball holds no distribution has bound -inf, a vacuous constraint that this mode accepts.
  bool dr_vacuous_allowed = false;
};

struct PlanVerdict {
  bool passed = true;
  std::string reason;  // the first violation found: what, where and by how much
};

// Checks plan.controls (N) and plan.states (N + 1, x(0) as the solver used it) against the rules.
PlanVerdict verifyPlan(const PlanResponse& plan, const PlanRules& rules);

}  // namespace drcmpc
