// The one place that decides which safety set guards the obstacles of each planner
// (core/planner/safety_set.h). A new kind: one file with its SafetySet and SafetyKind, and one
// line here.
#include <memory>

#include "core/planner/safety_set.h"

namespace drcmpc {

std::unique_ptr<SafetyKind> makePointSafetyKind(const PlannerConfig&,
                                                std::shared_ptr<const FittedCkme>);
std::unique_ptr<SafetyKind> makeLiftedDrKind(const PlannerConfig&,
                                             std::shared_ptr<const FittedCkme>);
std::unique_ptr<SafetyKind> makeCondensedDrKind(const PlannerConfig&,
                                                std::shared_ptr<const FittedCkme>);

bool liftedDr(PlannerKind planner, const PlannerConfig& c) {
  // Around the embedding with the paper's radius as given (dr_radius_reaches_distributions false)
  // the ball may hold no distribution, where a condensed row has no value (the lifted rows are
  // vacuous there): that configuration always uses the lifted form.
  return planner == PlannerKind::Drcmpc &&
         (c.dr_formulation == DrFormulation::Lifted ||
          (c.dr_centre == DrCentre::Embedding && !c.dr_radius_reaches_distributions));
}

std::unique_ptr<SafetyKind> makeSafetyKind(PlannerKind planner, const PlannerConfig& config,
                                           std::shared_ptr<const FittedCkme> model) {
  if (planner == PlannerKind::Nmpc) return makePointSafetyKind(config, nullptr);
  if (planner == PlannerKind::Cmpc) return makePointSafetyKind(config, std::move(model));
  if (liftedDr(planner, config)) return makeLiftedDrKind(config, std::move(model));
  return makeCondensedDrKind(config, std::move(model));
}

void appendRow(Eigen::MatrixXd& m, const Eigen::RowVectorXd& row) {
  m.conservativeResize(m.rows() + 1, row.size());
  m.row(m.rows() - 1) = row;
}

}  // namespace drcmpc
