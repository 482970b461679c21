#pragma once
// A planner's whole configuration, defaults in one place (docs/problem.md sections 2, 3, 5).
#include <map>
#include <string>

#include "core/model/bicycle.h"
#include "core/ocp/tracking_cost.h"
#include "core/predict/reachable_set.h"
#include "core/risk/ball_centre.h"
#include "core/risk/embedding_features.h"
#include "core/risk/reachable_support.h"
#include "core/solver/solver_options.h"

namespace drcmpc {

struct StateBox {
  State lo{-1e19, 0.0, 0.0, 0.0};                           // px free, py >= 0, theta >= 0, v >= 0
  State hi{1e19, 2.0, 2.0 * 3.14159265358979323846, 15.0};  // py <= 2, theta <= 2 pi, v <= 15
};
struct ControlBox {
  Control lo{-4.0, -0.5};  // a [m/s^2], delta [rad]
  Control hi{4.0, 0.5};
};

// How DRCMPC starts a solve when the previous plan is related (warm_start_radius):
//   cold         from the u_prev rollout and a strictly feasible certificate, as the first solve
//   primal       from the shifted previous solution; Ipopt initialises the multipliers itself
//   primal_dual  from the shifted previous solution and its multipliers (NMPC's and CMPC's way)
// Measured on closed-loop Scenario I (docs/benchmarks.md): primal-dual warm starts of the DR
// problem at mu_init 1e-6 often stall until the iteration limit (the certificate variables sit
// on a degenerate face when the constraint is slack), so cold is the default.
enum class DrWarmStart { Cold, Primal, PrimalDual };
const char* toString(DrWarmStart w);

// How DRCMPC poses its DR-CVaR constraint to Ipopt (docs/design.md, decision 15):
//   lifted     the certificate (w, t, g0) of every step and obstacle is a block of NLP variables,
//              with 2m + 1 rows per step (core/risk/dr_cvar_constraint.h)
//   condensed  one row per step and obstacle, the smoothed certified bound evaluated by an inner
//              barrier solve with exact implicit derivatives (core/risk/dr_condensed_constraint.h);
//              it needs the widened radius (dr_radius_reaches_distributions): without it DRCMPC
//              uses the lifted form
enum class DrFormulation { Lifted, Condensed };
const char* toString(DrFormulation f);

// DRCMPC: the support of the ambiguity set (docs/robustness.md). "samples": the CKME samples
// only (the paper; the worst case moves probability between them). "reachable": the samples and
// a grid of cells on the obstacle's reachable set near the ego (core/risk/reachable_support.h),
// so that a large radius keeps the ego sqrt(d_safe) from wherever the obstacle can be.
// Needs the condensed formulation.
enum class DrSupport { Samples, Reachable };
const char* toString(DrSupport s);

struct PlannerConfig {
  int horizon = 8;  // N
  BicycleModel model;
  StateBox state_bounds;
  ControlBox control_bounds;
  CostWeights weights;
  double y_ref = 0.5;         // [m] lateral reference (only matters with a weight on py)
  double v_ref = 15.0;        // [m/s] default target speed
  double d_safe = 0.5;        // [m^2] default squared safety distance
  double alpha = 0.1;         // default CVaR level
  double epsilon = 0.05;      // default MMD radius (the middle of the dial: docs/design.md, 18)
  int max_obstacles = 16;     // requests with more are invalid
  double soft_penalty = 1e4;  // rho of the exact L1 penalty on softened safety rows
  // Warm start only when the new x(0) is within this distance of the previous plan's x(1)
  // (weighted max-norm over [px, py, theta, v]): otherwise the previous plan is unrelated.
  double warm_start_radius = 1.0;
  // The lifted formulation's start (condensed DRCMPC warm-starts like NMPC and CMPC).
  DrWarmStart dr_warm_start = DrWarmStart::Cold;
  DrFormulation dr_formulation = DrFormulation::Condensed;
  // [m^2] condensed only: the largest excess of a smoothed row over the exact certified bound
  // (the inner barrier parameter is gap / (2m + 2)). Smaller is tighter and more curved.
  double dr_smoothing_gap = 1e-3;
  // DRCMPC: the centre of the MMD ball (core/risk/ball_centre.h). "distribution" (default): a
  // probability distribution made from the CKME weights, so that the balls are nested in epsilon
  // and epsilon is the radius as asked. "embedding": the paper's centre, the CKME embedding, with
  // the radius widened as below.
  DrCentre dr_centre = DrCentre::Distribution;
  // DRCMPC, embedding centre only: widen each step's MMD radius by the distance from the CKME
  // embedding to the nearest probability distribution (at the solve's starting plan), so that the
  // ambiguity set is never empty. The CKME weights have entries of either sign and the paper's
  // radius alone often leaves the ball without any distribution: the constraint is then vacuous
  // (risk = -inf). false: the paper's radius as given.
  bool dr_radius_reaches_distributions = true;
  // DRCMPC: weight rho of the proximal term (rho/2)|certificates|^2 on w, t, g0
  // (core/ocp/certificate_regularization.h). 0 disables it. It keeps every constraint exact.
  double dr_certificate_regularization = 1e-2;
  // DRCMPC's solver options over `solver`'s: adaptive mu, and at most dr_max_iterations per
  // attempt (the smaller of it and solver.max_iterations).
  // Measured on 80 replayed Scenario II steps (docs/benchmarks.md, "DRCMPC convergence"):
  // monotone mu cycled at a fixed barrier parameter on the near-flat certificate directions;
  // with the regularisation and adaptive mu, 30 of 40 failing steps solved (0 before) in 1/8
  // of the iterations, and a cap of 200 instead of 500 changed no outcome there.
  std::string dr_mu_strategy = "adaptive";
  int dr_max_iterations = 200;
  DrSupport dr_support = DrSupport::Reachable;
  // "reachable": the declared obstacle classes' physical limits (a request's obstacles[i].class
  // names one; default_obstacle_class otherwise) and the grid of support cells.
  std::map<std::string, ObstacleLimits> obstacle_classes = defaultObstacleClasses();
  std::string default_obstacle_class = "car";
  SupportGridOptions dr_support_grid;
  EmbeddingFeatureOptions features;
  SolverOptions solver;

  // The limits of the named class ("" the default class); std::invalid_argument naming the class
  // when it is not declared.
  const ObstacleLimits& obstacleLimits(const std::string& obstacle_class) const;
};

}  // namespace drcmpc
