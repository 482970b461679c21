#pragma once
// The order in which one plan() call tries to get a plan, as a ladder of named attempts
// (AttemptKind, core/planner/plan_status.h), each logged in PlanResponse::attempts:
//
//   After a plan with positive slack the soft problem goes first (then the hard one): the
//   situation is most likely still infeasible, which Ipopt takes long to prove. When x(0) alone
//   makes a safety row of step 1 fail (p(1) = p(0) + Ts v(0) (cos th(0), sin th(0)) whatever the
//   controls, and so are the step's prediction and bound), the hard problem is infeasible for
//   certain: the ladder goes straight to the soft rung (Ipopt had needed 20-500 iterations to
//   give up on it, e.g. with an obstacle on the ego).
//   hard problem (safety rows as posed)
//     cold | warm      warm when warm starts are on, a previous hard solution exists and x(0) is
//                      within warm_start_radius of its x(1); DRCMPC's lifted form starts cold
//                      instead (dr_warm_start "cold", its default; the condensed default
//                      warm-starts like NMPC and CMPC)
//     warm_retry       lifted DRCMPC in cold mode only: the cold solve did not converge and the
//                      previous hard solution is within the radius; retried from it
//     widened_radius   DRCMPC with dr_radius_reaches_distributions: the solve converged but at
//                      its solution the MMD ball no longer reaches a distribution at some step;
//                      the radii are widened there and the problem re-solved from the solution
//     widened_radius_cold   that re-solve failed: the same radii from a cold start
//   The last of these that converged is checked (core/planner/plan_check.h): accepted, the plan
//   is `solved`; otherwise (no convergence, or the check rejected it) the soft rung follows.
//   soft problem (safety rows with exact L1 slacks)
//     soft | soft_warm warm from the soft problem's own previous solution under the same rule
//     soft_widened_radius, soft_widened_radius_cold   as for the hard problem, at the soft
//                      solution (the radii were widened at each problem's start point)
//   Converged, it is `solved` when every slack is within constraint_tolerance and the plan
//   passes the hard problem's check, else `solved_soft` when it passes the soft check; a
//   rejected or failed soft solve leads to
//   lifted rungs       condensed DRCMPC with a lifted fallback (the constructor's
//                      `lifted_fallback`): the same ladder on the lifted form's problems, its
//                      attempts logged with the prefix "lifted_" (lifted_cold, lifted_soft, ...).
//                      The condensed rows can fail where the lifted form solves (inner solves
//                      without a minimiser at Ipopt's trial points); braking is worse than the
//                      lifted form's slower solve. When the condensed hard solve failed other than
//                      by infeasibility, the lifted rungs come before the condensed soft one,
//                      which is then skipped: on the same rows it failed the same way (135 of 148
//                      such instances of the independent family, bench/family_bench.cpp).
//   braking            the braking plan (core/planner/braking_plan.h): `fallback`, with the
//                      cause of the last rung's failure (FallbackCause)
//
// An attempt's status is "ok" for the one whose plan is returned, "rejected: <why>" for a
// converged one the check refused, and otherwise Ipopt's status.
#include <Eigen/Dense>

#include "core/planner/plan_check.h"
#include "core/planner/plan_status.h"
#include "core/planner/plan_types.h"
#include "core/planner/problem.h"

namespace drcmpc {

class SolveLadder {
 public:
  // situation: the validated request (core/planner/problem.h). lifted_fallback: the lifted
  // DRCMPC's problems for the same model and configuration, climbed when condensed DRCMPC's
  // rungs gave no plan (nullptr: none; ignored unless `problems` are condensed DRCMPC's).
  SolveLadder(PlannerProblems& problems, const Situation& situation, PlanResponse& out,
              PlannerProblems* lifted_fallback = nullptr);
  // Tries the hard rungs, then the soft one. True when a plan was accepted (it is in `out`
  // with its status); false when the braking rung is next. May throw on internal errors.
  bool climb();
  // Why the last rung tried gave no plan (after climb() returned false).
  FallbackCause failure() const { return failure_; }

 private:
  enum class Rung { Hard, Soft };
  // One rung: the problem of that rung, solved from its start (and re-solved as the radii
  // need); true when its plan was accepted.
  bool climb(Rung rung);
  // Reads the converged solution of p into out_ and judges it as the rung's rules say.
  bool accept(Rung rung, Problem& p);
  // DRCMPC: widens the radii so that the ball reaches a distribution at p's start plan.
  void widenAtStart(Problem& p);
  // DRCMPC: when the converged solution `solved` of p needs wider radii somewhere, widens them
  // and re-solves (warm_kind from the solution, then cold_kind from a cold start if that
  // fails); returns the summary of the last solve (`solved` itself when nothing needed it).
  SolveSummary widenAtSolution(Problem& p, const SolveSummary& solved, AttemptKind warm_kind,
                               AttemptKind cold_kind, bool& warm);
  // The hard and soft rungs of this ladder's problems, in the order the situation asks.
  bool climbRungs();
  // The largest violation of a step-1 safety row at the hard problem's cold start: the exact
  // DR bound (DRCMPC) or the point row's excess (NMPC, CMPC), which x(0) alone decides. Leaves
  // the problem's point (its warm-start memory) as it was; when the violation proves the hard
  // problem infeasible, widens the radii as the hard rung's start would have.
  double firstStepViolation();
  // Solves p from its current point and logs the attempt.
  SolveSummary attempt(AttemptKind kind, Problem& p, bool with_multipliers);
  // Marks the last attempt accepted or rejected; returns whether it was accepted.
  bool judge(const PlanVerdict& verdict, const char* problem);

  PlannerProblems& problems_;
  PlannerProblems* lifted_fallback_;
  const char* kind_prefix_ = "";  // "lifted_" on the fallback's ladder
  // With a lifted fallback: a hard solve that failed other than by infeasibility ends this
  // ladder's rungs (the lifted ones follow). hard_failed_: the hard rung's last solve failed so.
  bool rows_failed_ends_rungs_ = false;
  bool hard_failed_ = false;
  const Situation& s_;
  PlanResponse& out_;
  Instance* inst_ = nullptr;  // this request's problems (set by climb())
  bool widen_;
  // Radii per obstacle and step: requested (at least the minimum radius), effective.
  Eigen::MatrixXd eps_req_, eps_eff_;
  bool soft_first_ = false;  // the previous plan had positive slack: the soft rung goes first
  FallbackCause failure_ = FallbackCause::None;
};

}  // namespace drcmpc
