#pragma once
// What the two DRCMPC safety sets (lifted and condensed rows) share as the planner sees them: the
// exact certified bound they report per step (core/risk/certified_bound.h, at the returned
// positions, on the same support as the rows) with the dial's range (the saturation radius and the
// distance from the CKME embedding to the distributions, which the embedding centre's radius
// widening also needs), the support itself when asked, and the plan check's DR rules.
#include <Eigen/Dense>

#include "core/ocp/safety_constraint.h"
#include "core/planner/safety_set.h"
#include "core/predict/fitted_ckme.h"
#include "core/risk/ball_centre.h"
#include "core/risk/certified_bound.h"
#include "core/risk/sample_losses.h"
#include "core/risk/saturation_radius.h"
#include "core/risk/simplex_distance.h"

namespace drcmpc {

template <class Rows>
class DrSafetySetOver : public SafetySetOver<Rows> {
 public:
  DrSafetySetOver(const OcpLayout& layout, int obstacle, const CkmePredictor& predictor,
                  const PlannerConfig& config)
      : SafetySetOver<Rows>(layout, obstacle, predictor),
        layout_(layout),
        obstacle_(obstacle),
        predictor_(predictor),
        centre_(config.dr_centre),
        vacuous_allowed_(config.dr_centre == DrCentre::Embedding &&
                         !config.dr_radius_reaches_distributions) {
    this->rows_.setCentre(centre_);
  }

  void distanceToDistributions(const Eigen::VectorXd& x,
                               SafetySet::DistanceRow distance) const override {
    const FittedCkme& ckme = predictor_.ckme();
    for (int i = 1; i <= layout_.horizon; ++i) {
      stackPlan(layout_, x, i - 1, plan_);
      predictor_.context(i, plan_, z_);
      const Eigen::VectorXd beta = ckme.sampleWeights(ckme.step(i).beta(z_));
      distance[i - 1] = mmdDistanceToSimplex(ckme.dr(i).phi, beta).distance;
    }
  }

  double exactBound(const Eigen::VectorXd& x, const SafetyParameters& p, int i) override {
    return boundAt(x, p, i);
  }

  void report(const Eigen::VectorXd& x, const SafetyParameters& p, PlanResponse& out) override {
    std::vector<double> bounds, saturation, distance;
    ObstaclePrediction* prediction =
        p.report_support ? &out.obstacles[static_cast<size_t>(obstacle_)] : nullptr;
    for (int i = 1; i <= layout_.horizon; ++i) {
      bounds.push_back(boundAt(x, p, i));
      // The dial's range on the same support (boundAt left it in input_): the radius past which
      // B is the largest loss (less any margin the support adds, so that it compares with
      // epsilon_effective), and how far the CKME embedding is from every distribution on it.
      const double margin = input_.epsilon - p.epsilon[i - 1];
      saturation.push_back(std::max(
          saturationRadius(input_.phi, input_.beta, input_.c, p.alpha).radius - margin, 0.0));
      Eigen::VectorXd embedding_on_support = Eigen::VectorXd::Zero(input_.phi.rows());
      embedding_on_support.head(embedding_.size()) = embedding_;
      distance.push_back(mmdDistanceToSimplex(input_.phi, embedding_on_support).distance);
      if (prediction) prediction->support.push_back(stepSupport(i, input_.beta));
    }
    out.risk.push_back(std::move(bounds));
    out.saturation_radius.push_back(std::move(saturation));
    out.distance_to_distributions.push_back(std::move(distance));
    out.epsilon_effective.emplace_back(p.epsilon.data(), p.epsilon.data() + p.epsilon.size());
    reportSupport(out);
  }

  void addRules(const Eigen::VectorXd& x, const SafetyParameters& p, bool hard,
                PlanRules& rules) const override {
    rules.dr = true;
    ++rules.dr_obstacles;
    rules.dr_vacuous_allowed = vacuous_allowed_;
    if (hard || !layout_.soft) return;
    // The soft row is at most its slack sigma_i: the certificate it carries bounds the CVaR
    // objective by sigma_i / alpha (plus the constraint tolerance, within the limit).
    Eigen::RowVectorXd allowance(layout_.horizon);
    for (int i = 1; i <= layout_.horizon; ++i)
      allowance[i - 1] = std::max(x[layout_.slack(obstacle_, i)], 0.0) / p.alpha;
    appendRow(rules.dr_allowance, allowance);
  }

 protected:
  // The certified bound's input beyond the samples (the condensed rows' reachable cells).
  virtual void extendCertifiedInput(int i, const Eigen::Vector2d& position,
                                    CertifiedBoundInput& in) const {
    (void)i;
    (void)position;
    (void)in;
  }
  // The support's own fields of the response (the reachable support's margins).
  virtual void reportSupport(PlanResponse& out) const { (void)out; }
  // Step i's support as the response reports it: the samples (absolute) and the centre's weights
  // over the whole support; a support with cells adds them (the condensed rows' reachable cells).
  virtual StepSupport stepSupport(int i, const Eigen::VectorXd& centre_weights) const {
    const DrStepData& dr = predictor_.ckme().dr(i);
    StepSupport s;
    for (Eigen::Index j = 0; j < dr.Y.rows(); ++j)
      s.samples.push_back(predictor_.base(i) + dr.Y.row(j).transpose());
    s.weights.assign(centre_weights.data(), centre_weights.data() + centre_weights.size());
    return s;
  }

  OcpLayout layout_;
  int obstacle_;
  const CkmePredictor& predictor_;
  DrCentre centre_;

 private:
  // Step i's exact bound at plan x; leaves the step's certified input in input_ and the CKME
  // embedding's weights in embedding_ (for the rest of the report).
  double boundAt(const Eigen::VectorXd& x, const SafetyParameters& p, int i) {
    const FittedCkme& ckme = predictor_.ckme();
    stackPlan(layout_, x, i - 1, plan_);
    predictor_.context(i, plan_, z_);
    const DrStepData& dr = ckme.dr(i);
    const Eigen::Vector2d position = x.segment<2>(layout_.x(i, kPx));
    input_.c.resize(dr.Y.rows());
    sampleLosses(position, predictor_.base(i), dr.Y, p.d_safe, input_.c);
    // The ball's centre from its definition (ball_centre.h), not from the rows' maps.
    embedding_ = ckme.sampleWeights(ckme.step(i).beta(z_));
    input_.beta = centre_ == DrCentre::Embedding ? embedding_ : distributionCentre(embedding_);
    input_.phi = dr.phi;
    input_.epsilon = p.epsilon[i - 1];
    input_.alpha = p.alpha;
    // The same support as the rows (the reachable cells and their margin, if any).
    extendCertifiedInput(i, position, input_);
    bound_solver_.solve(input_, 1e-10, bound_result_);
    // The solver's bound is the objective at its final feasible point: >= B, and within
    // 1e-10 of it once converged. max_j c_j is another upper bound of B (every distribution's
    // CVaR of c is at most max_j c_j); it keeps an inner solve that stalled (a ball of radius
    // ~0 touching the simplex) from reporting a loose positive bound for far-away samples.
    return std::min(bound_result_.bound, input_.c.maxCoeff());
  }

  bool vacuous_allowed_;
  CertifiedBoundSolver bound_solver_;  // reused: no allocation per certified bound
  CertifiedBoundInput input_;
  CertifiedBoundResult bound_result_;
  Eigen::VectorXd embedding_;
  mutable Eigen::VectorXd plan_, z_;
};

// The ball's centre and the length scale of the kernel that measures it: the output kernel's of
// the model's first step (the trainer declares one for every step, fit.ambiguity_length_scale_m).
inline void describeBall(const PlannerConfig& config, const FittedCkme& model, PlanResponse& out) {
  out.dr_centre = toString(config.dr_centre);
  out.dr_kernel_length = model.model().steps.front().output_length_scale;
}

// DRCMPC's predictor: the CKME; the DR sets are built only over the predictor their kind made.
inline const CkmePredictor& ckmePredictor(const ObstaclePredictor& predictor) {
  return dynamic_cast<const CkmePredictor&>(predictor);
}

}  // namespace drcmpc
