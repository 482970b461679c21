// The one receding-horizon planner that NMPC, CMPC and DRCMPC share; they differ only in the
// predictor of each obstacle and in the safety constraint set (point or DR-CVaR). This file
// validates a request and resolves its parameters; the problems live in problem.h, the order
// of solves in solve_ladder.h.
#include <chrono>
#include <memory>
#include <string>

#include "core/planner/planner.h"
#include "core/planner/problem.h"
#include "core/planner/request_validation.h"
#include "core/planner/solve_ladder.h"

namespace drcmpc {
namespace {

class MpcPlanner final : public Planner {
 public:
  MpcPlanner(PlannerKind kind, const PlannerConfig& config, std::shared_ptr<const FittedCkme> m)
      : problems_(kind, config, std::move(m)) {}
  PlannerKind kind() const override { return problems_.kind(); }
  void resetWarmStart() override {
    problems_.resetWarmStart();
    if (lifted_fallback_) lifted_fallback_->resetWarmStart();
  }
  PlanResponse plan(const PlanRequest& request) noexcept override;

 private:
  // Condensed DRCMPC on the samples' support: the same problems in the lifted form, the ladder's
  // last rungs before braking (core/planner/solve_ladder.h). Built on first use; the lifted rows
  // have no reachable support, so there is none for it.
  PlannerProblems* liftedFallback() {
    const PlannerConfig& c = problems_.config();
    if (problems_.kind() != PlannerKind::Drcmpc || problems_.lifted() ||
        c.dr_support != DrSupport::Samples)
      return nullptr;
    if (!lifted_fallback_) {
      PlannerConfig lifted = c;
      lifted.dr_formulation = DrFormulation::Lifted;
      lifted_fallback_ =
          std::make_unique<PlannerProblems>(PlannerKind::Drcmpc, lifted, problems_.model());
    }
    return lifted_fallback_.get();
  }
  PlannerProblems problems_;
  std::unique_ptr<PlannerProblems> lifted_fallback_;
};

PlanResponse MpcPlanner::plan(const PlanRequest& request) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  const PlannerConfig& c = problems_.config();
  const PlannerKind kind = problems_.kind();
  const auto& model = problems_.model();
  PlanResponse out;
  out.request_id = request.request_id;
  out.planner = toString(kind);
  if (model) {
    out.model_name = model->model().name;
    out.model_version = model->model().version;
  }
  auto finish = [&]() -> PlanResponse {
    // Report the state as requested, not its clamp into the bounds (they differ by <= 1e-6).
    if (!out.states.empty()) out.states.front() = request.ego;
    out.solve_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  auto invalid = [&](const std::string& field, const std::string& msg) {
    out.status = PlanStatus::Invalid;
    out.field = field;
    out.message = field + ": " + msg;
    return finish();
  };
  Situation s;
  s.request = request;
  // What stops the ladder short of a plan, unless an exception does.
  FallbackCause cause = FallbackCause::InternalError;
  PlanRequest& r = s.request;
  try {
    if (auto err = validateRequest(r, c)) return invalid(err->field, err->message);
    // Validation allows a solver-tolerance excursion past the bounds; the NLP gets the clamp.
    r.ego = r.ego.cwiseMax(c.state_bounds.lo).cwiseMin(c.state_bounds.hi);
    r.u_prev = r.u_prev.cwiseMax(c.control_bounds.lo).cwiseMin(c.control_bounds.hi);
    s.d_safe = r.d_safe.value_or(c.d_safe);
    s.alpha = r.alpha.value_or(c.alpha);
    s.v_ref = r.v_ref.value_or(c.v_ref);
    s.epsilon = Eigen::VectorXd::Constant(c.horizon, r.epsilon.value_or(c.epsilon));
    if (r.epsilon_from_model && kind == PlannerKind::Drcmpc) {
      for (int i = 1; i <= c.horizon; ++i) {
        const auto& e = model->model().steps[static_cast<size_t>(i - 1)].epsilon;
        if (!e)
          return invalid("epsilon", "is \"model\" but model '" + model->model().name +
                                        "' has no calibrated epsilon for step " +
                                        std::to_string(i));
        s.epsilon[i - 1] = *e;
      }
    }
    SolveLadder ladder(problems_, s, out, liftedFallback());
    if (ladder.climb()) return finish();
    cause = ladder.failure();
  } catch (const std::exception& e) {
    out.message += std::string("internal error: ") + e.what() + "; ";
  } catch (...) {
    out.message += "internal error; ";
  }
  // Neither problem gave an accepted plan: brake.
  brake(c, r, cause, out);
  return finish();
}

}  // namespace

std::unique_ptr<Planner> makePlanner(PlannerKind kind, const PlannerConfig& config,
                                     std::shared_ptr<const FittedCkme> model) {
  return std::make_unique<MpcPlanner>(kind, config, std::move(model));
}

}  // namespace drcmpc
