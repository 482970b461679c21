// DRCMPC's condensed safety set (the default): one row per step, the smoothed certified bound of
// core/risk/dr_condensed_constraint.h, on the samples or on the reachable support.
#include <memory>

#include "core/planner/dr_safety_set.h"
#include "core/predict/reachable_set.h"
#include "core/risk/dr_condensed_constraint.h"
#include "core/risk/reachable_support.h"

namespace drcmpc {
namespace {

// The smallest radius the condensed rows are given around a distribution centre: the inner
// barrier problem needs some interior. Reported in epsilon_effective (as any raise of the
// radius is).
constexpr double kMinimumRadiusAroundDistribution = 0.005;

class CondensedDrSet final : public DrSafetySetOver<DrCondensedConstraint> {
 public:
  CondensedDrSet(const OcpLayout& layout, int obstacle, const CkmePredictor& predictor,
                 const PlannerConfig& config)
      : DrSafetySetOver(layout, obstacle, predictor, config), config_(config) {}

  void setParameters(const SafetyParameters& p) override {
    rows_.setParameters(p.d_safe, p.alpha, p.epsilon, p.smoothing_gap);
  }
  void prepareStart(const Eigen::VectorXd& x, const ObstacleObservation& obstacle) override {
    if (!reachable()) return;
    // The cells of each step lie around the point of the reachable box nearest to the start
    // point's planned position: fixed during a solve (the rows' features stay constant), and
    // around where the plan will be, as a start is a shifted previous plan or a rollout.
    // The obstacle's declared class bounds where it can be (validated with the request).
    boxes_ = reachableBoxes(obstacle.state, config_.obstacleLimits(obstacle.obstacle_class),
                            config_.model.dt, layout_.horizon);
    std::vector<std::vector<SupportCell>> cells(static_cast<size_t>(layout_.horizon));
    for (int i = 1; i <= layout_.horizon; ++i)
      cells[static_cast<size_t>(i - 1)] =
          supportCells(boxes_[static_cast<size_t>(i - 1)], x.segment<2>(layout_.x(i, kPx)),
                       config_.dr_support_grid);
    rows_.setSupport(cells, config_.dr_support_grid, supportFeatureOptions(config_.features));
  }
  int slackRow(int i) const override { return i - 1; }
  void rowSuccessors(int offset, std::vector<int>& successor) const override {
    for (int r = 0; r < layout_.horizon - 1; ++r)
      successor[static_cast<size_t>(offset + r)] = offset + r + 1;
  }
  void resetWarmStart() override { rows_.resetWarmStart(); }

 protected:
  void extendCertifiedInput(int i, const Eigen::Vector2d& position,
                            CertifiedBoundInput& in) const override {
    rows_.extendCertifiedInput(i, position, in);
  }
  void reportSupport(PlanResponse& out) const override {
    if (!reachable()) return;
    std::vector<double> margin;
    for (int i = 1; i <= layout_.horizon; ++i) margin.push_back(rows_.supportMargin(i));
    out.dr_support_margin.push_back(std::move(margin));
  }
  StepSupport stepSupport(int i, const Eigen::VectorXd& centre_weights) const override {
    StepSupport s = DrSafetySetOver::stepSupport(i, centre_weights);
    if (!reachable() || boxes_.size() < static_cast<size_t>(i)) return s;
    const PositionBox& box = boxes_[static_cast<size_t>(i - 1)];
    s.has_box = true;
    s.box_lo = box.lo;
    s.box_hi = box.hi;
    for (const SupportCell& cell : rows_.supportCells(i)) s.cells.push_back(cell.centre);
    return s;
  }

 private:
  bool reachable() const { return config_.dr_support == DrSupport::Reachable; }
  const PlannerConfig& config_;
  std::vector<PositionBox> boxes_;  // R_1..R_N of the last start (the reachable support)
};

class CondensedDrKind final : public SafetyKind {
 public:
  CondensedDrKind(const PlannerConfig& config, std::shared_ptr<const FittedCkme> model)
      : config_(config), model_(std::move(model)) {}
  std::unique_ptr<ObstaclePredictor> makePredictor() const override {
    return std::make_unique<CkmePredictor>(model_);
  }
  std::unique_ptr<SafetySet> makeSet(const OcpLayout& layout, int obstacle,
                                     const ObstaclePredictor& predictor) const override {
    return std::make_unique<CondensedDrSet>(layout, obstacle, ckmePredictor(predictor), config_);
  }
  // A ball of radius ~0 around the nominal embedding leaves the inner barrier problem almost no
  // interior (its dual is nearly a point) and Newton's method stalls: on the Scenario I
  // snapshot, radii 0 and 0.02 braked, 0.05 solved. 0.05 is the study's smallest radius.
  // Around a distribution the ball holds its centre at every radius and the inner problem only
  // needs some interior: kMinimumRadiusAroundDistribution (Dial.* and LadderDrcmpc.* plan at 0).
  double minimumRadius() const override {
    return config_.dr_centre == DrCentre::Embedding ? 0.05 : kMinimumRadiusAroundDistribution;
  }
  // Around the embedding the condensed rows are undefined (the inner problem unbounded) where the
  // ball holds no distribution, so they always widen (safety_kinds.cpp sends the paper's radius
  // as given to the lifted rows), with room for that distance to grow as the plan moves during a
  // solve. A ball around a distribution is never empty and is not widened.
  // Measured on the 40-step Scenario II benchmark episode (2 obstacles, N_s = 8): widening by
  // 1.0 x the start plan's distance gave 15,293 inner failures and 12 braking steps; 1.5 x gave
  // 1,600 and 1; 3 x gave 0 and 1 (docs/design.md, decision 15).
  bool widensRadius() const override { return config_.dr_centre == DrCentre::Embedding; }
  double wideningFactor() const override { return 1.5; }
  void describe(const Eigen::VectorXd& epsilon, PlanResponse& out) const override {
    out.dr_support = toString(config_.dr_support);
    out.epsilon.assign(epsilon.data(), epsilon.data() + epsilon.size());
    describeBall(config_, *model_, out);
  }

 private:
  PlannerConfig config_;  // the sets refer to it: a kind outlives the problems it built
  std::shared_ptr<const FittedCkme> model_;
};

}  // namespace

std::unique_ptr<SafetyKind> makeCondensedDrKind(const PlannerConfig& config,
                                                std::shared_ptr<const FittedCkme> model) {
  return std::make_unique<CondensedDrKind>(config, std::move(model));
}

}  // namespace drcmpc
