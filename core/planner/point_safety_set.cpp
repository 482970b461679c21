// NMPC's and CMPC's safety set: the point rows of core/ocp/safety_constraint.h against the
// predictor's mean (constant velocity, or the CKME conditioned on the ego's plan).
#include <memory>

#include "core/ocp/safety_constraint.h"
#include "core/planner/safety_set.h"

namespace drcmpc {
namespace {

class PointSafetySet final : public SafetySetOver<SafetyConstraint> {
 public:
  PointSafetySet(const OcpLayout& layout, int obstacle, const ObstaclePredictor& predictor)
      : SafetySetOver(layout, obstacle, predictor),
        layout_(layout),
        obstacle_(obstacle),
        predictor_(predictor) {}

  void setParameters(const SafetyParameters& p) override { rows_.setSquaredSafeDistance(p.d_safe); }
  int slackRow(int i) const override { return i - 1; }
  void rowSuccessors(int offset, std::vector<int>& successor) const override {
    for (int r = 0; r < layout_.horizon - 1; ++r)
      successor[static_cast<size_t>(offset + r)] = offset + r + 1;
  }
  void addRules(const Eigen::VectorXd& x, const SafetyParameters&, bool hard,
                PlanRules& rules) const override {
    appendRow(rules.safety_excess, excess(x, /*with_slack=*/!hard));
    appendRow(rules.safety_allowance, allowance(x, rules.state_box));
  }

 private:
  // Per step, the row's value minus its upper bound at x (> 0: violated), with the row's slack
  // (soft problems) or without it.
  Eigen::RowVectorXd excess(Eigen::VectorXd x, bool with_slack) const {
    if (layout_.soft && !with_slack)
      for (int i = 1; i <= layout_.horizon; ++i) x[layout_.slack(obstacle_, i)] = 0.0;
    Eigen::VectorXd g(layout_.horizon), lo(layout_.horizon), hi(layout_.horizon);
    rows_.values(x, g);
    rows_.bounds(lo, hi);
    return (g - hi).transpose();
  }
  // Per step, the most the row can change when Ipopt moves the plan's positions back into `box`
  // (plan_check.h), to first order through its gradient.
  Eigen::RowVectorXd allowance(const Eigen::VectorXd& x, const StateBox& box) const {
    const Eigen::Vector2d move(boundMove(box.lo[kPx], box.hi[kPx]),
                               boundMove(box.lo[kPy], box.hi[kPy]));
    Eigen::RowVectorXd out(layout_.horizon);
    Eigen::VectorXd plan;
    Eigen::MatrixXd dq;
    for (int i = 1; i <= layout_.horizon; ++i) {
      stackPlan(layout_, x, predictor_.dependence(i), plan);
      const Eigen::Vector2d r = x.segment<2>(layout_.x(i, kPx)) - predictor_.mean(i, plan, &dq);
      // d(-||r||^2) = -2 r^T (dp - dq dplan); every position moves by at most `move`.
      const Eigen::VectorXd plan_move = move.replicate(plan.size() / 2, 1);
      const Eigen::Vector2d dr =
          move +
          (plan.size() > 0 ? Eigen::Vector2d(dq.cwiseAbs() * plan_move) : Eigen::Vector2d::Zero());
      out[i - 1] = 2.0 * r.norm() * dr.norm();
    }
    return out;
  }

  OcpLayout layout_;
  int obstacle_;
  const ObstaclePredictor& predictor_;
};

// NMPC's predictions are constant velocity; CMPC's the CKME conditioned on the plan.
class PointSafetyKind final : public SafetyKind {
 public:
  PointSafetyKind(const PlannerConfig& config, std::shared_ptr<const FittedCkme> model)
      : dt_(config.model.dt), model_(std::move(model)) {}
  std::unique_ptr<ObstaclePredictor> makePredictor() const override {
    if (!model_) return std::make_unique<ConstantVelocityPredictor>(dt_);
    return std::make_unique<CkmePredictor>(model_);
  }
  std::unique_ptr<SafetySet> makeSet(const OcpLayout& layout, int obstacle,
                                     const ObstaclePredictor& predictor) const override {
    return std::make_unique<PointSafetySet>(layout, obstacle, predictor);
  }

 private:
  double dt_;
  std::shared_ptr<const FittedCkme> model_;
};

}  // namespace

std::unique_ptr<SafetyKind> makePointSafetyKind(const PlannerConfig& config,
                                                std::shared_ptr<const FittedCkme> model) {
  return std::make_unique<PointSafetyKind>(config, std::move(model));
}

}  // namespace drcmpc
