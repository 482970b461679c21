#include "core/planner/solve_ladder.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace drcmpc {
namespace {

// [m^2] A step-1 row violated by more than this at the start is violated at every point the
// hard problem allows (its p(1) differs from the start's by the solver's constraint tolerance):
// far above kDrBoundLimit and the plan check's tolerances, far below any real violation.
constexpr double kProvenViolation = 1e-4;

// What differs between the two rungs' solves: the attempt kinds they log, and their names.
struct RungNames {
  AttemptKind cold, warm, widened, widened_cold;
  const char* problem;
};

constexpr RungNames kHardRung{AttemptKind::Cold, AttemptKind::Warm, AttemptKind::WidenedRadius,
                              AttemptKind::WidenedRadiusCold, "hard"};
constexpr RungNames kSoftRung{AttemptKind::Soft, AttemptKind::SoftWarm,
                              AttemptKind::SoftWidenedRadius, AttemptKind::SoftWidenedRadiusCold,
                              "soft"};

}  // namespace

SolveLadder::SolveLadder(PlannerProblems& problems, const Situation& situation, PlanResponse& out,
                         PlannerProblems* lifted_fallback)
    : problems_(problems),
      lifted_fallback_(lifted_fallback),
      s_(situation),
      out_(out),
      widen_(problems.safetyKind().widensRadius()) {}

bool SolveLadder::climb() {
  const bool fallback = lifted_fallback_ && problems_.kind() == PlannerKind::Drcmpc &&
                        !problems_.lifted() && lifted_fallback_->lifted();
  rows_failed_ends_rungs_ = fallback;
  if (climbRungs()) return true;
  if (!fallback) return false;
  SolveLadder lifted(*lifted_fallback_, s_, out_);
  lifted.kind_prefix_ = "lifted_";
  out_.message += "condensed rows gave no plan: the lifted form; ";
  if (lifted.climbRungs()) return true;
  failure_ = lifted.failure();
  return false;
}

bool SolveLadder::climbRungs() {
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
  eps_req_ = eps_req_.cwiseMax(problems_.safetyKind().minimumRadius());
  eps_eff_ = eps_req_;
  // After a softened plan the situation is most likely still infeasible, and Ipopt needs many
  // iterations to prove a hard problem infeasible: start with the soft one. Its exact L1 penalty
  // has zero slack whenever the hard problem is feasible (and is then reported solved), so only
  // the order changes, not what a plan may be called.
  soft_first_ = inst.soft.remembers() &&
                inst.soft.rememberedSlack() > problems_.config().solver.constraint_tolerance;
  if (soft_first_) return climb(Rung::Soft) || climb(Rung::Hard);
  // x(0) alone violates a step-1 row: no plan satisfies the hard problem; only the soft one can
  // give one.
  const double violation = firstStepViolation();
  if (violation > kProvenViolation) {
    soft_first_ = true;
    out_.message += "hard problem: infeasible, x(0) violates a step-1 safety row by " +
                    std::to_string(violation) + "; ";
    return climb(Rung::Soft);
  }
  if (climb(Rung::Hard)) return true;
  // The condensed rows failed (not an infeasibility): the lifted rungs go next.
  if (rows_failed_ends_rungs_ && hard_failed_) return false;
  return climb(Rung::Soft);
}

double SolveLadder::firstStepViolation() {
  Problem& p = inst_->hard;
  if (p.safety.empty()) return -std::numeric_limits<double>::infinity();
  const PrimalDual kept = p.point;
  problems_.setParameters(p, s_, eps_eff_);
  problems_.startPoint(p, s_, /*allow_warm=*/false);
  double worst = -std::numeric_limits<double>::infinity();
  if (problems_.kind() == PlannerKind::Drcmpc) {
    // The exact bound at the requested radii (widening only raises it): -inf (a ball without a
    // distribution) decides nothing. Step 1 alone: the rest of the report is not needed here.
    worst = problems_.firstStepBound(p, s_, eps_eff_);
  } else {
    const PlanRules rules = problems_.rules(p, s_, /*hard=*/true);
    if (rules.safety_excess.size() > 0) worst = rules.safety_excess.col(0).maxCoeff();
  }
  if (worst > kProvenViolation && widen_) {
    // The radii the hard rung would have been solved at (widened at its own start, warm or
    // cold), so that skipping it changes only the order of solves, not the soft rung's rows.
    p.point = kept;
    problems_.startPoint(p, s_, !problems_.safetyKind().startsCold());
    widenAtStart(p);
  }
  p.point = kept;
  return worst;
}

void SolveLadder::widenAtStart(Problem& p) {
  // Radii that reach a distribution at this problem's start plan; they only ever grow.
  eps_eff_ = eps_eff_.cwiseMax(eps_req_ + problems_.safetyKind().wideningFactor() *
                                              problems_.distanceToDistributions(p));
  problems_.setParameters(p, s_, eps_eff_);
}

SolveSummary SolveLadder::attempt(AttemptKind kind, Problem& p, bool with_multipliers) {
  const SolveSummary s = p.solver->solve(p.point, with_multipliers);
  out_.iterations += s.iterations;
  out_.attempts.push_back({std::string(kind_prefix_) + toString(kind), toString(s.status),
                           s.iterations, s.solve_ms, s.evaluation_errors});
  return s;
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
  failure_ = FallbackCause::CheckRejected;
  return false;
}

SolveSummary SolveLadder::widenAtSolution(Problem& p, const SolveSummary& solved,
                                          AttemptKind warm_kind, AttemptKind cold_kind,
                                          bool& warm) {
  // The weights moved with the plan: if the ball no longer reaches a distribution at the
  // solution, widen it there and re-solve once from the solution.
  const Eigen::MatrixXd needed =
      eps_req_ + problems_.safetyKind().wideningFactor() * problems_.distanceToDistributions(p);
  if (!(needed.array() > eps_eff_.array() + 1e-9).any()) return solved;
  eps_eff_ = eps_eff_.cwiseMax(needed);
  problems_.setParameters(p, s_, eps_eff_);
  SolveSummary s = attempt(warm_kind, p, true);
  if (s.usable()) return s;
  // From the old solution at mu_init_warm the widened constraint starts violated and the
  // barrier cannot recover; a cold start at the widened radii usually can.
  problems_.startPoint(p, s_, false);
  warm = false;
  return attempt(cold_kind, p, false);
}

bool SolveLadder::climb(Rung rung) {
  const SafetyKind& kind = problems_.safetyKind();
  const bool hard = rung == Rung::Hard;
  const RungNames& names = hard ? kHardRung : kSoftRung;
  Problem& p = hard ? inst_->hard : inst_->soft;
  problems_.setParameters(p, s_, eps_eff_);
  // A kind that starts cold (the lifted DRCMPC's default) keeps the previous solution of the hard
  // rung for one warm retry if the cold solve fails.
  const bool cold = kind.startsCold();
  const bool can_retry_warm = hard && cold && p.remembers();
  PrimalDual previous;
  if (can_retry_warm) previous = p.point;
  bool warm = problems_.startPoint(p, s_, !cold);
  // Each problem starts elsewhere (the soft one perhaps first, after a softened plan).
  if (widen_) widenAtStart(p);
  const bool with_multipliers = warm && kind.warmStartsMultipliers();
  SolveSummary s = attempt(warm ? names.warm : names.cold, p, with_multipliers);
  if (can_retry_warm && !s.usable()) {
    p.point = std::move(previous);
    if (problems_.startPoint(p, s_, true)) {
      warm = true;
      s = attempt(AttemptKind::WarmRetry, p, true);
    }
  }
  // The radii were fixed at the start; the solution may have moved where they no longer reach
  // a distribution (a vacuous bound): widen them there.
  if (widen_ && s.usable()) s = widenAtSolution(p, s, names.widened, names.widened_cold, warm);
  out_.solver_status = toString(s.status);
  // The first rung tried says whether the plan started warm (the hard one, unless the soft one
  // went first).
  if (hard || soft_first_) out_.warm_started = warm;
  if (hard) hard_failed_ = !s.usable() && s.status != SolveStatus::Infeasible;
  if (!s.usable()) {
    p.forget();
    failure_ =
        s.status == SolveStatus::TimeLimit ? FallbackCause::Deadline : FallbackCause::NotConverged;
    out_.message += std::string(names.problem) + " problem: " + toString(s.status) + " after " +
                    std::to_string(s.iterations) + " iterations; ";
    return false;
  }
  if (!accept(rung, p)) {
    p.forget();
    return false;
  }
  return true;
}

bool SolveLadder::accept(Rung rung, Problem& p) {
  const double tolerance = problems_.config().solver.constraint_tolerance;
  problems_.fillPlan(p, *inst_, s_, eps_eff_, out_);
  if (rung == Rung::Hard) {
    if (!judge(verifyPlan(out_, problems_.rules(p, s_, /*hard=*/true)), "hard")) return false;
    p.remember();
    // A fresh soft solve after a hard success would start cold; keep it consistent.
    inst_->soft.forget();
    out_.status = PlanStatus::Solved;
    out_.message = "converged (" + out_.solver_status + ")";
    return true;
  }
  // A soft solution whose slacks are all zero (to the constraint tolerance) satisfies the
  // hard constraints: with an exact penalty it is a solution of the hard problem, reached
  // through the better-conditioned elastic formulation. The hard problem's check confirms it.
  const bool hard_holds =
      out_.max_slack <= tolerance && verifyPlan(out_, problems_.rules(p, s_, /*hard=*/true)).passed;
  if (!hard_holds && !judge(verifyPlan(out_, problems_.rules(p, s_, /*hard=*/false)), "soft"))
    return false;
  out_.attempts.back().status = "ok";
  out_.status = hard_holds ? PlanStatus::Solved : PlanStatus::SolvedSoft;
  p.remember(out_.max_slack);
  inst_->hard.seedFromSoft(p);
  out_.message += hard_holds ? "the L1-softened problem converged with zero slack"
                             : "softened safety constraints converged, largest slack " +
                                   std::to_string(out_.max_slack) + " m^2";
  return true;
}

}  // namespace drcmpc
