// DRCMPC's lifted safety set: the DR-CVaR rows of core/risk/dr_cvar_constraint.h, with the
// certificate (w, t, g0) of every step among the NLP's variables.
#include <algorithm>
#include <memory>

#include "core/planner/dr_safety_set.h"
#include "core/risk/dr_cvar_constraint.h"

namespace drcmpc {
namespace {

class LiftedDrSet final : public DrSafetySetOver<DrCvarConstraint> {
 public:
  using DrSafetySetOver::DrSafetySetOver;

  void setParameters(const SafetyParameters& p) override {
    rows_.setParameters(p.d_safe, p.alpha, p.epsilon);
  }
  void initialGuess(Eigen::VectorXd& x) const override { rows_.initialGuess(x); }
  int slackRow(int i) const override { return rows_.rowOfStep(i); }
  void rowSuccessors(int offset, std::vector<int>& successor) const override {
    // A step's block of 2 m + 1 rows moves to the next step's where both have the same samples.
    for (int i = 1; i < layout_.horizon; ++i) {
      if (rows_.samples(i) != rows_.samples(i + 1)) continue;
      const int rows = 2 * rows_.samples(i) + 1, a = offset + rows_.rowOfStep(i),
                b = offset + rows_.rowOfStep(i + 1);
      for (int r = 0; r < rows; ++r) successor[static_cast<size_t>(a + r)] = b + r;
    }
  }
};

class LiftedDrKind final : public SafetyKind {
 public:
  LiftedDrKind(const PlannerConfig& config, std::shared_ptr<const FittedCkme> model)
      : config_(config), model_(std::move(model)) {}
  std::unique_ptr<ObstaclePredictor> makePredictor() const override {
    return std::make_unique<CkmePredictor>(model_);
  }
  std::unique_ptr<SafetySet> makeSet(const OcpLayout& layout, int obstacle,
                                     const ObstaclePredictor& predictor) const override {
    return std::make_unique<LiftedDrSet>(layout, obstacle, ckmePredictor(predictor), config_);
  }
  std::vector<int> blockRanks() const override {
    std::vector<int> ranks;
    for (int i = 1; i <= config_.horizon; ++i)
      ranks.push_back(static_cast<int>(model_->dr(i).phi.cols()));
    return ranks;
  }
  SolverOptions solverOptions(const SolverOptions& planner) const override {
    SolverOptions options = planner;
    options.mu_strategy = config_.dr_mu_strategy;
    options.max_iterations = std::min(planner.max_iterations, config_.dr_max_iterations);
    return options;
  }
  // The lifted rows stay defined (vacuous) where the ball holds no distribution, and keep the
  // paper's widening (1 x the distance), when the radius is widened at all.
  bool widensRadius() const override { return config_.dr_radius_reaches_distributions; }
  // PlannerConfig::dr_warm_start (default cold: decision 13 of docs/design.md).
  bool startsCold() const override { return config_.dr_warm_start == DrWarmStart::Cold; }
  bool warmStartsMultipliers() const override {
    return config_.dr_warm_start != DrWarmStart::Primal;
  }
  void describe(const Eigen::VectorXd& epsilon, PlanResponse& out) const override {
    out.dr_support = toString(DrSupport::Samples);
    out.epsilon.assign(epsilon.data(), epsilon.data() + epsilon.size());
    describeBall(config_, *model_, out);
  }

 private:
  PlannerConfig config_;
  std::shared_ptr<const FittedCkme> model_;
};

}  // namespace

std::unique_ptr<SafetyKind> makeLiftedDrKind(const PlannerConfig& config,
                                             std::shared_ptr<const FittedCkme> model) {
  return std::make_unique<LiftedDrKind>(config, std::move(model));
}

}  // namespace drcmpc
