#include "core/planner/plan_status.h"

#include <stdexcept>
#include <string>

namespace drcmpc {

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::Solved:
      return "solved";
    case PlanStatus::SolvedSoft:
      return "solved_soft";
    case PlanStatus::Fallback:
      return "fallback";
    case PlanStatus::Invalid:
      return "invalid";
  }
  return "invalid";
}

const char* toString(FallbackCause c) {
  switch (c) {
    case FallbackCause::None:
      return "";
    case FallbackCause::NotConverged:
      return "not_converged";
    case FallbackCause::CheckRejected:
      return "check_rejected";
    case FallbackCause::InternalError:
      return "internal_error";
    case FallbackCause::WorkerLost:
      return "worker_lost";
    case FallbackCause::Deadline:
      return "deadline";
  }
  return "";
}

FallbackCause fallbackCauseFromName(const std::string& n) {
  for (FallbackCause c :
       {FallbackCause::None, FallbackCause::NotConverged, FallbackCause::CheckRejected,
        FallbackCause::InternalError, FallbackCause::WorkerLost, FallbackCause::Deadline})
    if (n == toString(c)) return c;
  throw std::invalid_argument("unknown fallback cause '" + n +
                              "' (expected not_converged, check_rejected, internal_error, "
                              "worker_lost or deadline)");
}

const char* toString(PlannerKind k) {
  switch (k) {
    case PlannerKind::Nmpc:
      return "nmpc";
    case PlannerKind::Cmpc:
      return "cmpc";
    case PlannerKind::Drcmpc:
      return "drcmpc";
  }
  return "nmpc";
}

PlannerKind plannerKindFromName(const std::string& n) {
  if (n == "nmpc") return PlannerKind::Nmpc;
  if (n == "cmpc") return PlannerKind::Cmpc;
  if (n == "drcmpc") return PlannerKind::Drcmpc;
  throw std::invalid_argument("unknown planner '" + n + "' (expected nmpc, cmpc or drcmpc)");
}

const char* toString(DrFormulation f) {
  return f == DrFormulation::Lifted ? "lifted" : "condensed";
}

const char* toString(DrSupport s) { return s == DrSupport::Reachable ? "reachable" : "samples"; }

const ObstacleLimits& PlannerConfig::obstacleLimits(const std::string& obstacle_class) const {
  const std::string& name = obstacle_class.empty() ? default_obstacle_class : obstacle_class;
  const auto it = obstacle_classes.find(name);
  if (it == obstacle_classes.end())
    throw std::invalid_argument("obstacle class \"" + name + "\" is not declared");
  return it->second;
}

const char* toString(DrWarmStart w) {
  switch (w) {
    case DrWarmStart::Cold:
      return "cold";
    case DrWarmStart::Primal:
      return "primal";
    case DrWarmStart::PrimalDual:
      return "primal_dual";
  }
  return "cold";
}

const char* toString(AttemptKind k) {
  switch (k) {
    case AttemptKind::Cold:
      return "cold";
    case AttemptKind::Warm:
      return "warm";
    case AttemptKind::WarmRetry:
      return "warm_retry";
    case AttemptKind::WidenedRadius:
      return "widened_radius";
    case AttemptKind::WidenedRadiusCold:
      return "widened_radius_cold";
    case AttemptKind::Soft:
      return "soft";
    case AttemptKind::SoftWarm:
      return "soft_warm";
    case AttemptKind::SoftWidenedRadius:
      return "soft_widened_radius";
    case AttemptKind::SoftWidenedRadiusCold:
      return "soft_widened_radius_cold";
    case AttemptKind::Braking:
      return "braking";
  }
  return "braking";
}

}  // namespace drcmpc
