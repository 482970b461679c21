// PlannerSuite: one planner of each kind the model allows, chosen per request.
#include "core/planner/planner.h"

namespace drcmpc {

PlannerSuite::PlannerSuite(const PlannerConfig& config, std::shared_ptr<const FittedCkme> model)
    : config_(config), model_(std::move(model)) {
  planners_[PlannerKind::Nmpc] = makePlanner(PlannerKind::Nmpc, config_);
  if (model_) {
    planners_[PlannerKind::Cmpc] = makePlanner(PlannerKind::Cmpc, config_, model_);
    planners_[PlannerKind::Drcmpc] = makePlanner(PlannerKind::Drcmpc, config_, model_);
  }
}

PlanResponse PlannerSuite::plan(const PlanRequest& r) noexcept {
  auto refuse = [&](const std::string& message) {
    PlanResponse out;
    out.request_id = r.request_id;
    out.planner = r.planner;
    out.status = PlanStatus::Invalid;
    out.field = "planner";
    out.message = "planner: " + message;
    return out;
  };
  PlannerKind kind;
  try {
    kind = plannerKindFromName(r.planner);
  } catch (const std::exception& e) {
    return refuse(e.what());
  }
  auto it = planners_.find(kind);
  if (it == planners_.end())
    return refuse("'" + r.planner + "' needs a CKME model and none is loaded");
  return it->second->plan(r);
}

}  // namespace drcmpc
