#pragma once
// A CKME model made ready for planning: every step's operator factorised once, and the
// DR-CVaR constraint's per-step data (docs/problem.md section 5), shared read-only by every planner
// and predictor that uses the model.
//
// DR samples. In the residual_cv output form the CKME weights need not sum to one, so the
// nominal embedding sum_j beta_j k(y_j, .) is not a probability's. We complete it with a virtual
// sample at residual 0 (the constant-velocity position) carrying 1 - sum_j beta_j: the mean of
// the completed embedding is exactly CMPC's mean prediction, and far from the data the DR
// constraint falls back to a ball around the constant-velocity point instead of becoming
// vacuous. In the paper's position form no sample is added.
//
// With Phi from embeddingFeatures (K_X ~ Phi Phi^T over the m samples, virtual one last):
//   sum_j beta_j (K_X gamma)_j = e^T w + k(z)^T M w
//   residual_cv: e = Phi_virtual^T,  M = A^{-1} Phi_data - (A^{-1} 1) Phi_virtual
//   position:    e = 0,              M = A^{-1} Phi
// where A = K_Z + N_s lambda I.
#include <Eigen/Dense>
#include <memory>
#include <vector>

#include "core/predict/ckme_model.h"
#include "core/predict/ckme_step.h"
#include "core/predict/context.h"
#include "core/predict/obstacle_predictor.h"
#include "core/risk/embedding_features.h"

namespace drcmpc {

struct DrStepData {
  Eigen::MatrixXd Y;    // m x 2 sample outputs (data rows, then the virtual 0 in residual form)
  Eigen::MatrixXd phi;  // m x r features of the output kernel over Y
  Eigen::VectorXd e;    // r
  Eigen::MatrixXd M;    // N_s x r
};

// b(z) = Phi^T beta(z) = e + M^T k(z) for features Phi over the step's samples (rows 0..N_s-1),
// then the virtual sample (row N_s, when virtual_sample) and then any further support points,
// which carry no nominal weight (core/risk/reachable_support.h).
void embeddingWeightMaps(const CkmeStep& step, bool virtual_sample, const Eigen::MatrixXd& phi,
                         Eigen::VectorXd& e, Eigen::MatrixXd& M);

class FittedCkme {
 public:
  explicit FittedCkme(CkmeModel model, const EmbeddingFeatureOptions& features = {});

  const CkmeModel& model() const { return model_; }
  ContextSpec spec() const { return ContextSpec::of(model_); }
  int horizon() const { return model_.horizon; }
  const CkmeStep& step(int i) const { return steps_[static_cast<size_t>(i - 1)]; }
  const DrStepData& dr(int i) const { return dr_[static_cast<size_t>(i - 1)]; }
  bool hasVirtualSample() const { return model_.output == CkmeOutput::ResidualCv; }
  // Full weights on the DR samples Y for given beta (adds the virtual sample's mass).
  Eigen::VectorXd sampleWeights(const Eigen::VectorXd& beta) const;

 private:
  CkmeModel model_;
  std::vector<CkmeStep> steps_;
  std::vector<DrStepData> dr_;
};

// CMPC's and DRCMPC's prediction for one obstacle.
class CkmePredictor final : public ObstaclePredictor {
 public:
  explicit CkmePredictor(std::shared_ptr<const FittedCkme> ckme);
  const char* name() const override { return "ckme"; }
  void prepare(const State& ego0, const State& obstacle0) override;
  int dependence(int i) const override { return i - 1; }
  Eigen::Vector2d mean(int i, const Eigen::Ref<const Eigen::VectorXd>& plan,
                       Eigen::MatrixXd* dq) const override;
  void meanHessian(int i, const Eigen::Ref<const Eigen::VectorXd>& plan,
                   const Eigen::Vector2d& weights, Eigen::MatrixXd& H) const override;

  const FittedCkme& ckme() const { return *ckme_; }
  // Context z_i for the given plan (the variable part of z_i is rows 2 .. 2i-1).
  void context(int i, const Eigen::Ref<const Eigen::VectorXd>& plan, Eigen::VectorXd& z) const;
  // World position the step-i outputs are added to.
  const Eigen::Vector2d& base(int i) const { return base_[static_cast<size_t>(i - 1)]; }

 private:
  std::shared_ptr<const FittedCkme> ckme_;
  std::vector<Eigen::VectorXd> z_fixed_;
  std::vector<Eigen::Vector2d> base_;
  Eigen::Vector2d p0_ = Eigen::Vector2d::Zero();
  // Workspace: predictors belong to one planner, used by one thread.
  mutable Eigen::VectorXd z_, k_, output_weights_;
  mutable Eigen::MatrixXd G_, Hz_;
};

}  // namespace drcmpc
