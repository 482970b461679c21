#pragma once
// The planners behind one interface (docs/problem.md section 1): NMPC (constant velocity), CMPC
// (CKME predictions conditioned on the ego's plan) and DRCMPC (CVaR of the collision constraint
// bounded over the MMD ball around the CKME). plan() never throws: every outcome is a status.
//
//   solved       Ipopt converged on the problem as posed (or on the softened one with zero slack)
//                and the plan passed the plan check (core/planner/plan_check.h)
//   solved_soft  it did not; the safety rows softened by an exact L1 penalty did converge, and
//                the plan passed the check with its slacks
//   fallback     neither did: a braking plan (maximum deceleration, heading straightened)
//   invalid      the request failed validation (field and message say why); nothing solved
// PlanResponse::attempts logs each solve tried (the solve ladder, core/planner/solve_ladder.h).
#include <map>
#include <memory>
#include <string>

#include "core/planner/braking_plan.h"  // brakingPlan()
#include "core/planner/plan_types.h"
#include "core/planner/planner_config.h"
#include "core/predict/fitted_ckme.h"

namespace drcmpc {

enum class PlannerKind { Nmpc, Cmpc, Drcmpc };
const char* toString(PlannerKind k);
// Throws std::invalid_argument for an unknown name.
PlannerKind plannerKindFromName(const std::string& name);

class Planner {
 public:
  virtual ~Planner() = default;
  virtual PlannerKind kind() const = 0;
  virtual PlanResponse plan(const PlanRequest& request) noexcept = 0;
  // Forget the previous solution: the next plan() starts cold.
  virtual void resetWarmStart() = 0;
};

// Builds a planner. CMPC and DRCMPC need a model (std::invalid_argument otherwise).
std::unique_ptr<Planner> makePlanner(PlannerKind kind, const PlannerConfig& config,
                                     std::shared_ptr<const FittedCkme> model = nullptr);

// One planner of each kind that the model allows, dispatched on request.planner.
class PlannerSuite {
 public:
  PlannerSuite(const PlannerConfig& config, std::shared_ptr<const FittedCkme> model);
  PlanResponse plan(const PlanRequest& request) noexcept;
  const PlannerConfig& config() const { return config_; }
  bool hasModel() const { return model_ != nullptr; }
  // Every planner's next plan() starts cold.
  void resetWarmStart() {
    for (auto& [kind, planner] : planners_) planner->resetWarmStart();
  }

 private:
  PlannerConfig config_;
  std::shared_ptr<const FittedCkme> model_;
  std::map<PlannerKind, std::unique_ptr<Planner>> planners_;
};

}  // namespace drcmpc
