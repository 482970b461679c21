#pragma once
// The NLPs a planner solves and everything done to them between solves: building them (once per
// obstacle count), setting a request's parameters, choosing start points (cold or shifted warm),
// and reading a plan out of a solution. The order of solves is not decided here but in
// core/planner/solve_ladder.h.
#include <Eigen/Dense>
#include <map>
#include <memory>
#include <vector>

#include "core/ocp/dynamics_constraint.h"
#include "core/ocp/nlp.h"
#include "core/ocp/ocp_layout.h"
#include "core/ocp/safety_constraint.h"
#include "core/ocp/tracking_cost.h"
#include "core/planner/plan_types.h"
#include "core/planner/planner.h"
#include "core/planner/planner_config.h"
#include "core/predict/fitted_ckme.h"
#include "core/risk/certified_bound.h"
#include "core/risk/dr_condensed_constraint.h"
#include "core/risk/dr_cvar_constraint.h"
#include "core/solver/ipopt_solver.h"

namespace drcmpc {

// One NLP (hard or soft) for a fixed obstacle count, with its solver and last solution.
struct Problem {
  OcpLayout layout;
  std::unique_ptr<Nlp> nlp;
  TrackingCost* cost = nullptr;
  DynamicsConstraint* dynamics = nullptr;
  // The per-obstacle safety sets (addSafetySets): point rows (NMPC, CMPC) or DR-CVaR (DRCMPC).
  std::vector<SafetyConstraint*> safety;
  std::vector<DrCvarConstraint*> dr;                 // lifted DRCMPC
  std::vector<DrCondensedConstraint*> dr_condensed;  // condensed DRCMPC
  std::unique_ptr<IpoptSolver> solver;
  std::vector<int> var_successor, row_successor;
  PrimalDual point;
  bool has_last = false;
  State last_x1 = State::Zero();
  double last_slack = 0.0;  // [m^2] the largest slack of the last solution (soft problems)
};

// Everything for one obstacle count: the obstacles' predictors, shared by both problems.
struct Instance {
  std::vector<std::unique_ptr<ObstaclePredictor>> predictors;
  Problem hard, soft;
};

// The state box of one request's NLP: the configured one, with py's widened at every step to
// include py(1), which x(0) alone decides (setParameters says why). The plan check uses it too.
StateBox requestStateBox(const PlannerConfig& config, const State& ego);

// After a soft solution: the hard problem's variables and rows are a prefix of the soft one's
// (slacks come last, rows are the same), so the next hard solve can start warm from it.
void warmHardFromSoft(Instance& inst);

class PlannerProblems {
 public:
  PlannerProblems(PlannerKind kind, const PlannerConfig& config,
                  std::shared_ptr<const FittedCkme> model);
  PlannerKind kind() const { return kind_; }
  const PlannerConfig& config() const { return config_; }
  const std::shared_ptr<const FittedCkme>& model() const { return model_; }
  // DRCMPC with the certificate variables in the NLP (PlannerConfig::dr_formulation). With the
  // paper's radius as given (dr_radius_reaches_distributions false) the ball may hold no
  // distribution, where a condensed row has no value (the lifted rows are vacuous there): that
  // configuration always uses the lifted form.
  bool lifted() const {
    return kind_ == PlannerKind::Drcmpc && (config_.dr_formulation == DrFormulation::Lifted ||
                                            !config_.dr_radius_reaches_distributions);
  }
  // How much the widened radius grows with the distance to the distributions: the condensed
  // rows are undefined (the inner problem unbounded) where the ball holds no distribution, so
  // they get room for that distance to grow as the plan moves during a solve.
  double wideningFactor() const;
  // DRCMPC on the reachable support (PlannerConfig::dr_support; condensed only).
  bool supportReachable() const {
    return kind_ == PlannerKind::Drcmpc && !lifted() && config_.dr_support == DrSupport::Reachable;
  }
  // The smallest radius the safety rows accept (0 but for condensed DRCMPC).
  double minimumRadius() const;

  // The problems for this obstacle count, built on first use.
  Instance& instance(int obstacles);
  // Forget every previous solution: the next solves start cold.
  void resetWarmStart();

  void setParameters(Problem& p, const PlanRequest& r, double squared_safe_distance, double alpha,
                     double v_ref, const Eigen::MatrixXd& eps);
  // Fills p.point with a start; returns whether it is a warm start.
  bool startPoint(Problem& p, const PlanRequest& r, Instance& inst, double squared_safe_distance,
                  bool allow_warm);
  // Per obstacle and step: the MMD distance from the CKME embedding at the start point's plan
  // to the nearest distribution (core/risk/simplex_distance.h).
  Eigen::MatrixXd distanceToDistributions(const Problem& p, const Instance& inst) const;
  // The plan at p's solution: controls, states (x(0) = r.ego), predictions, cost, largest slack,
  // and for DRCMPC the exact certified bound per obstacle and step.
  void fillPlan(const Problem& p, const Instance& inst, const PlanRequest& r,
                double squared_safe_distance, double alpha, const Eigen::VectorXd& eps,
                const Eigen::MatrixXd& eps_eff, PlanResponse& out);
  // NMPC, CMPC: per obstacle and step, each point safety row's value minus its upper bound at
  // p's solution (> 0: violated), with the row's slack (soft problems) or without it.
  Eigen::MatrixXd safetyExcess(const Problem& p, bool with_slack) const;
  // NMPC, CMPC: per obstacle and step, the most the safety row can change when Ipopt moves the
  // plan's positions back into `box` (plan_check.h), to first order through its gradient.
  Eigen::MatrixXd safetyAllowance(const Problem& p, const Instance& inst,
                                  const StateBox& box) const;

 private:
  void buildProblem(Instance& inst, Problem& p, int obstacles, bool soft);
  // The reachable support's cells around p's start point (a no-op on the samples' support).
  void setSupport(Problem& p, const PlanRequest& r) const;
  // The one place that decides which safety set guards each obstacle.
  void addSafetySets(Instance& inst, Problem& p, int obstacles);
  // Constraint rows shift by one step within each set of per-step rows (warm starts).
  void setRowSuccessors(Problem& p);

  PlannerKind kind_;
  PlannerConfig config_;
  std::shared_ptr<const FittedCkme> model_;
  std::map<int, std::unique_ptr<Instance>> instances_;
  CertifiedBoundSolver bound_solver_;  // reused: no allocation per certified bound
  CertifiedBoundResult bound_result_;
};

}  // namespace drcmpc
