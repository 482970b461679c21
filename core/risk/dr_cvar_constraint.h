#pragma once
// The distributionally robust CVaR collision constraint (paper eq:dro_cvar_safety, reformulation
// after_approx; docs/problem.md section 5) per obstacle, in the well-posed parametrisation of
// core/risk/embedding_features.h. Per step i = 1..N, with samples p_hat_j(i) = base_i + Y_j,
// c_j = d_safe - ||p(i) - p_hat_j(i)||^2, f_j = (Phi w)_j and ||f||_H = ||w||:
//
//   (A)   g0 + b(z_i)^T w + eps_i sqrt(||w||^2 + eta^2) - alpha t [- sigma_i] <= 0
//   (B_j) c_j + t - g0 - f_j <= 0    written  -||p(i) - p_hat_j||^2 + t - g0 - f_j <= -d_safe
//   (C_j) -g0 - f_j <= 0                                                         (m rows each)
//
// (B) and (C) split (c_j + t)_+ <= g0 + f_j into smooth rows. The norm is smoothed as
// sqrt(||w||^2 + eta^2) >= ||w|| (eta = 1e-3): conservative by at most eps * eta, and unlike the
// epigraph ||w||^2 <= s^2 it has a gradient at w = 0, where the epigraph's constraint
// qualification fails and Ipopt needed tens of extra iterations whenever the constraint was
// inactive. sum_j c_j(z) f_j = b(z)^T w = e^T w + k(z)^T M w, with c(z) the ball's centre
// (core/risk/ball_centre.h: a distribution made from the CKME weights, or the CKME weights
// themselves), depends on the plan through z_i, whose exact derivatives enter (A)'s Jacobian and
// Hessian. Rows per step: 2m + 1; Jacobian
// entries grow as m (r + 4): linear in N_s for the bounded feature rank r.
#include "core/ocp/nlp.h"
#include "core/ocp/ocp_layout.h"
#include "core/predict/fitted_ckme.h"
#include "core/risk/ball_centre.h"

namespace drcmpc {

class DrCvarConstraint final : public ConstraintSet {
 public:
  DrCvarConstraint(const OcpLayout& layout, int obstacle, const CkmePredictor& predictor);
  std::string name() const override { return "dr_cvar[" + std::to_string(obstacle_) + "]"; }
  int rows() const override { return rows_; }
  void setParameters(double squared_safe_distance, double alpha,
                     const Eigen::VectorXd& epsilon_per_step) {
    squared_safe_distance_ = squared_safe_distance;
    alpha_ = alpha;
    eps_ = epsilon_per_step;
  }
  // The ball's centre (default: the distribution).
  void setCentre(DrCentre centre) { centre_ = centre; }
  DrCentre centre() const { return centre_; }
  void bounds(Eigen::Ref<Eigen::VectorXd> lo, Eigen::Ref<Eigen::VectorXd> hi) const override;
  void values(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) const override;
  void jacobianStructure(std::vector<SparseEntry>& out) const override;
  void jacobianValues(const Eigen::VectorXd& x, double* vals) const override;
  void hessianStructure(std::vector<SparseEntry>& out) const override;
  void hessianValues(const Eigen::VectorXd& x, const Eigen::Ref<const Eigen::VectorXd>& lambda,
                     double* vals) const override;

  int samples(int i) const { return static_cast<int>(pred_.ckme().dr(i).Y.rows()); }
  int rowOfStep(int i) const { return step_row_[static_cast<size_t>(i - 1)]; }
  // A suitable start for (w, t, g0) given the positions in x: w = 0, t = 0,
  // g0 = max_j (c_j)_+ + margin.
  void initialGuess(Eigen::VectorXd& x) const;

 private:
  OcpLayout layout_;
  int obstacle_;
  const CkmePredictor& pred_;
  int rows_ = 0;
  std::vector<int> step_row_;
  static constexpr double kEta = 1e-3;  // norm smoothing [-]
  double squared_safe_distance_ = 0.5, alpha_ = 0.1;
  Eigen::VectorXd eps_;
  DrCentre centre_ = DrCentre::Distribution;
  std::vector<BallCentre> centres_;  // per step, over the samples' features
  mutable Eigen::VectorXd plan_, z_, k_, Mw_, losses_;
  mutable Eigen::MatrixXd G_, Hz_, loss_gradients_;
};

}  // namespace drcmpc
