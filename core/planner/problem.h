#pragma once
// The NLPs a planner solves and everything done to them between solves: building them (once per
// obstacle count), setting a request's parameters, choosing start points (cold or shifted warm),
// remembering accepted solutions for the next start, and reading a plan out of a solution. The
// order of solves is not decided here but in core/planner/solve_ladder.h; what guards each
// obstacle is a SafetySet (core/planner/safety_set.h), whose kind this file never asks.
#include <Eigen/Dense>
#include <map>
#include <memory>
#include <vector>

#include "core/ocp/dynamics_constraint.h"
#include "core/ocp/nlp.h"
#include "core/ocp/ocp_layout.h"
#include "core/ocp/tracking_cost.h"
#include "core/planner/plan_check.h"
#include "core/planner/plan_types.h"
#include "core/planner/planner.h"
#include "core/planner/planner_config.h"
#include "core/planner/safety_set.h"
#include "core/predict/fitted_ckme.h"
#include "core/solver/ipopt_solver.h"

namespace drcmpc {

// One validated request with its parameters resolved against the configuration.
struct Situation {
  PlanRequest request;  // x(0) and u_prev clamped into their boxes
  double d_safe = 0.5;  // [m^2] the squared safety distance (the request field's name)
  double alpha = 0.1;
  double v_ref = 15.0;
  Eigen::VectorXd epsilon;  // the requested MMD radius per step
};

// One NLP (hard or soft) for a fixed obstacle count, with its solver and its current point.
struct Problem {
  OcpLayout layout;
  std::unique_ptr<Nlp> nlp;
  TrackingCost* cost = nullptr;
  DynamicsConstraint* dynamics = nullptr;
  std::vector<SafetySet*> safety;  // one per obstacle, owned by nlp
  std::unique_ptr<IpoptSolver> solver;
  std::vector<int> var_successor, row_successor;
  // The solver's point: the start it is given, then its solution. After remember() it is also
  // the memory the next start may shift.
  PrimalDual point;

  // The warm-start memory, written only through these three. remember(): `point` is an accepted
  // solution (with its largest slack, soft problems) that the next solve may start from;
  // forget(): it is not; seedFromSoft(): this hard problem's memory is the soft problem's
  // accepted solution (the hard variables and rows are a prefix of the soft ones: slacks last).
  void remember(double largest_slack = 0.0);
  void forget() { has_last_ = false; }
  void seedFromSoft(const Problem& soft);
  // Whether a start at ego may shift the remembered solution: x(0) within `radius` of its x(1)
  // (per unit of [m, m, 0.2 rad, m/s]).
  bool canShift(const State& ego, double radius) const;
  bool remembers() const { return has_last_; }
  double rememberedSlack() const { return last_slack_; }

 private:
  bool has_last_ = false;
  State last_x1_ = State::Zero();
  double last_slack_ = 0.0;  // [m^2] the largest slack of the remembered solution
};

// Everything for one obstacle count: the obstacles' predictors, shared by both problems.
struct Instance {
  std::vector<std::unique_ptr<ObstaclePredictor>> predictors;
  Problem hard, soft;
};

// The state box of one request's NLP: the configured one, with py's widened at every step to
// include py(1), which x(0) alone decides (setParameters says why). The plan check uses it too.
StateBox requestStateBox(const PlannerConfig& config, const State& ego);

class PlannerProblems {
 public:
  PlannerProblems(PlannerKind kind, const PlannerConfig& config,
                  std::shared_ptr<const FittedCkme> model);
  PlannerKind kind() const { return kind_; }
  const PlannerConfig& config() const { return config_; }
  const std::shared_ptr<const FittedCkme>& model() const { return model_; }
  bool lifted() const { return liftedDr(kind_, config_); }
  // The kind of safety set that guards this planner's obstacles, with its ladder policies.
  const SafetyKind& safetyKind() const { return *safety_kind_; }

  // The problems for this obstacle count, built on first use.
  Instance& instance(int obstacles);
  // Forget every previous solution: the next solves start cold.
  void resetWarmStart();

  // The request's parameters, with `radius` the MMD radius per obstacle (row) and step.
  void setParameters(Problem& p, const Situation& s, const Eigen::MatrixXd& radius);
  // Fills p.point with a start; returns whether it is a warm start.
  bool startPoint(Problem& p, const Situation& s, bool allow_warm);
  // Per obstacle and step: the MMD distance from the CKME embedding at p's point's plan to the
  // nearest distribution (core/risk/simplex_distance.h); 0 for sets without a ball.
  Eigen::MatrixXd distanceToDistributions(const Problem& p) const;
  // The plan at p's solution: controls, states (x(0) = the request's), predictions, cost, largest
  // slack, and what each safety set reports (DRCMPC: the exact certified bound per obstacle and
  // step at `radius`).
  void fillPlan(Problem& p, const Instance& inst, const Situation& s, const Eigen::MatrixXd& radius,
                PlanResponse& out);
  // The largest finite exact certified bound at step 1 over the obstacles of p's point, at
  // `radius` (what fillPlan reports as each obstacle's first risk); -inf if none is finite or
  // the kind has no bound.
  double firstStepBound(Problem& p, const Situation& s, const Eigen::MatrixXd& radius);
  // The plan check's rules for p's solution: the hard problem's (slacks ignored) or the soft's.
  PlanRules rules(const Problem& p, const Situation& s, bool hard) const;

 private:
  void buildProblem(Instance& inst, Problem& p, int obstacles, bool soft);
  // Constraint rows shift by one step within each set of per-step rows (warm starts).
  void setRowSuccessors(Problem& p);
  SafetyParameters safetyParameters(const Situation& s, const Eigen::MatrixXd& radius,
                                    int obstacle) const;

  PlannerKind kind_;
  PlannerConfig config_;
  std::shared_ptr<const FittedCkme> model_;
  std::unique_ptr<SafetyKind> safety_kind_;  // before instances_: their sets refer to it
  std::map<int, std::unique_ptr<Instance>> instances_;
};

}  // namespace drcmpc
