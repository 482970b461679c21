#include "core/planner/solve_ladder.h"

#include <algorithm>
#include <chrono>
#include <string>

#include "core/planner/braking_plan.h"

namespace drcmpc {

SolveLadder::SolveLadder(PlannerProblems& problems, const Situation& situation, PlanResponse& out)
    : problems_(problems),
      s_(situation),
      out_(out),
      dr_(problems.kind() == PlannerKind::Drcmpc),
      widen_(dr_ && problems.config().dr_radius_reaches_distributions) {}

bool SolveLadder::climb() {
  const PlanRequest& r = s_.request;
  Instance& inst = problems_.instance(static_cast<int>(r.obstacles.size()));
  inst_ = &inst;
  for (size_t o = 0; o < r.obstacles.size(); ++o)
    inst.predictors[o]->prepare(r.ego, r.obstacles[o].state);
  // Effective radii per obstacle and step: the requested ones, widened (by default) so that
  // the MMD ball always reaches a distribution; fixed from the hard problem's start point.
  eps_req_ = s_.epsilon.transpose().replicate(static_cast<Eigen::Index>(r.obstacles.size()), 1);
  // The condensed rows' inner problem needs room inside the ball; a radius below the planner's
  // minimum is raised to it (B grows with epsilon: only more conservative).
  eps_req_ = eps_req_.cwiseMax(problems_.minimumRadius());
  eps_eff_ = eps_req_;
  // After a softened plan the situation is most likely still infeasible, and Ipopt needs many
  // iterations to prove a hard problem infeasible: start with the soft one. Its exact L1 penalty
  // has zero slack whenever the hard problem is feasible (and is then reported solved), so only
  // the order changes, not what a plan may be called.
  soft_first_ =
      inst.soft.has_last && inst.soft.last_slack > problems_.config().solver.constraint_tolerance;
  if (soft_first_) return climbSoft(inst) || climbHard(inst);
  return climbHard(inst) || climbSoft(inst);
}

void SolveLadder::widenAtStart(Problem& p, Instance& inst) {
  // Radii that reach a distribution at this problem's start plan; they only ever grow.
  eps_eff_ = eps_eff_.cwiseMax(eps_req_ + problems_.wideningFactor() *
                                              problems_.distanceToDistributions(p, inst));
  problems_.setParameters(p, s_.request, s_.d_safe, s_.alpha, s_.v_ref, eps_eff_);
}

SolveSummary SolveLadder::attempt(AttemptKind kind, Problem& p, bool with_multipliers) {
  const SolveSummary s = p.solver->solve(p.point, with_multipliers);
  out_.iterations += s.iterations;
  out_.attempts.push_back({toString(kind), toString(s.status), s.iterations, s.solve_ms});
  return s;
}

PlanRules SolveLadder::rules(const Problem& p, bool hard) const {
  const PlannerConfig& c = problems_.config();
  PlanRules rules;
  rules.model = c.model;
  rules.state_box = requestStateBox(c, s_.request.ego);
  rules.control_box = c.control_bounds;
  rules.tolerance = c.solver.constraint_tolerance;
  if (!dr_) {
    rules.safety_excess = problems_.safetyExcess(p, /*with_slack=*/!hard);
    rules.safety_allowance = problems_.safetyAllowance(p, *inst_, rules.state_box);
    return rules;
  }
  const OcpLayout& L = p.layout;
  rules.dr = true;
  rules.dr_obstacles = L.obstacles;
  rules.dr_vacuous_allowed = !c.dr_radius_reaches_distributions;
  if (!hard && L.soft) {
    // The soft row (A) is at most its slack sigma_i: the certificate it carries bounds the
    // CVaR objective by sigma_i / alpha (plus the constraint tolerance, within the limit).
    rules.dr_allowance.resize(L.obstacles, L.horizon);
    for (int o = 0; o < L.obstacles; ++o)
      for (int i = 1; i <= L.horizon; ++i)
        rules.dr_allowance(o, i - 1) = std::max(p.point.x[L.slack(o, i)], 0.0) / s_.alpha;
  }
  return rules;
}

bool SolveLadder::judge(const PlanVerdict& verdict, const char* problem) {
  PlanAttempt& last = out_.attempts.back();
  if (verdict.passed) {
    last.status = "ok";
    return true;
  }
  last.status = "rejected: " + verdict.reason;
  out_.message += std::string(problem) + " problem: converged (" + out_.solver_status +
                  ") but the plan check rejected it: " + verdict.reason + "; ";
  return false;
}

SolveSummary SolveLadder::widenAtSolution(Problem& p, Instance& inst, const SolveSummary& solved,
                                          AttemptKind warm_kind, AttemptKind cold_kind,
                                          bool& warm) {
  const PlanRequest& r = s_.request;
  // The weights moved with the plan: if the ball no longer reaches a distribution at the
  // solution, widen it there and re-solve once from the solution.
  const Eigen::MatrixXd needed =
      eps_req_ + problems_.wideningFactor() * problems_.distanceToDistributions(p, inst);
  if (!(needed.array() > eps_eff_.array() + 1e-9).any()) return solved;
  eps_eff_ = eps_eff_.cwiseMax(needed);
  problems_.setParameters(p, r, s_.d_safe, s_.alpha, s_.v_ref, eps_eff_);
  SolveSummary s = attempt(warm_kind, p, true);
  if (s.usable()) return s;
  // From the old solution at mu_init_warm the widened constraint starts violated and the
  // barrier cannot recover; a cold start at the widened radii usually can.
  problems_.startPoint(p, r, inst, s_.d_safe, false);
  warm = false;
  return attempt(cold_kind, p, false);
}

bool SolveLadder::climbHard(Instance& inst) {
  const PlannerConfig& c = problems_.config();
  const PlanRequest& r = s_.request;
  Problem& p = inst.hard;
  problems_.setParameters(p, r, s_.d_safe, s_.alpha, s_.v_ref, eps_eff_);
  // DRCMPC starts cold (PlannerConfig::dr_warm_start); the previous solution is kept for
  // one warm retry if the cold solve fails.
  const bool dr_cold = problems_.lifted() && c.dr_warm_start == DrWarmStart::Cold;
  const bool can_retry_warm = dr_cold && p.has_last;
  PrimalDual previous;
  if (can_retry_warm) previous = p.point;
  bool warm = problems_.startPoint(p, r, inst, s_.d_safe, !dr_cold);
  if (widen_) widenAtStart(p, inst);
  const bool with_multipliers =
      warm && !(problems_.lifted() && c.dr_warm_start == DrWarmStart::Primal);
  SolveSummary s = attempt(warm ? AttemptKind::Warm : AttemptKind::Cold, p, with_multipliers);
  if (can_retry_warm && !s.usable()) {
    p.point = std::move(previous);
    if (problems_.startPoint(p, r, inst, s_.d_safe, true)) {
      warm = true;
      s = attempt(AttemptKind::WarmRetry, p, true);
    }
  }
  if (widen_ && s.usable())
    s = widenAtSolution(p, inst, s, AttemptKind::WidenedRadius, AttemptKind::WidenedRadiusCold,
                        warm);
  out_.solver_status = toString(s.status);
  out_.warm_started = warm;
  if (!s.usable()) {
    p.has_last = false;
    out_.message += "hard problem: " + std::string(toString(s.status)) + " after " +
                    std::to_string(s.iterations) + " iterations; ";
    return false;
  }
  problems_.fillPlan(p, inst, r, s_.d_safe, s_.alpha, s_.epsilon, eps_eff_, out_);
  if (!judge(verifyPlan(out_, rules(p, /*hard=*/true)), "hard")) {
    p.has_last = false;
    return false;
  }
  p.has_last = true;
  p.last_x1 = p.point.x.segment<4>(p.layout.x(1, 0));
  // A fresh soft solve after a hard success would start cold; keep it consistent.
  inst.soft.has_last = false;
  out_.status = PlanStatus::Solved;
  out_.message = "converged (" + out_.solver_status + ")";
  return true;
}

bool SolveLadder::climbSoft(Instance& inst) {
  const PlannerConfig& c = problems_.config();
  const PlanRequest& r = s_.request;
  Problem& p = inst.soft;
  problems_.setParameters(p, r, s_.d_safe, s_.alpha, s_.v_ref, eps_eff_);
  const bool dr_cold = problems_.lifted() && c.dr_warm_start == DrWarmStart::Cold;
  bool warm = problems_.startPoint(p, r, inst, s_.d_safe, !dr_cold);
  // The soft problem starts elsewhere than the hard one (or first, after a softened plan).
  if (widen_) widenAtStart(p, inst);
  const bool with_multipliers =
      warm && !(problems_.lifted() && c.dr_warm_start == DrWarmStart::Primal);
  SolveSummary s = attempt(warm ? AttemptKind::SoftWarm : AttemptKind::Soft, p, with_multipliers);
  if (soft_first_) out_.warm_started = warm;
  // The radii were fixed at the hard problem's start; the soft solution may have moved where
  // they no longer reach a distribution (a vacuous bound): widen them as the hard rung does.
  if (widen_ && s.usable())
    s = widenAtSolution(p, inst, s, AttemptKind::SoftWidenedRadius,
                        AttemptKind::SoftWidenedRadiusCold, warm);
  out_.solver_status = toString(s.status);
  if (!s.usable()) {
    p.has_last = false;
    out_.message += "soft problem: " + std::string(toString(s.status)) + " after " +
                    std::to_string(s.iterations) + " iterations; ";
    return false;
  }
  problems_.fillPlan(p, inst, r, s_.d_safe, s_.alpha, s_.epsilon, eps_eff_, out_);
  // A soft solution whose slacks are all zero (to the constraint tolerance) satisfies the
  // hard constraints: with an exact penalty it is a solution of the hard problem, reached
  // through the better-conditioned elastic formulation. The hard problem's check confirms it.
  const bool hard_holds = out_.max_slack <= c.solver.constraint_tolerance &&
                          verifyPlan(out_, rules(p, /*hard=*/true)).passed;
  if (!hard_holds && !judge(verifyPlan(out_, rules(p, /*hard=*/false)), "soft")) {
    p.has_last = false;
    return false;
  }
  out_.attempts.back().status = "ok";
  out_.status = hard_holds ? PlanStatus::Solved : PlanStatus::SolvedSoft;
  p.has_last = true;
  p.last_x1 = p.point.x.segment<4>(p.layout.x(1, 0));
  p.last_slack = out_.max_slack;
  warmHardFromSoft(inst);
  out_.message += hard_holds ? "the L1-softened problem converged with zero slack"
                             : "softened safety constraints converged, largest slack " +
                                   std::to_string(out_.max_slack) + " m^2";
  return true;
}

void SolveLadder::brake(const PlannerConfig& config, const PlanRequest& r, PlanResponse& out) {
  const auto t0 = std::chrono::steady_clock::now();
  out.status = PlanStatus::Fallback;
  out.message += "braking plan";
  fillBrakingPlan(config, r, out);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out.attempts.push_back({toString(AttemptKind::Braking), "ok", 0, ms});
}

}  // namespace drcmpc
