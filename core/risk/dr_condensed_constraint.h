#pragma once
// The distributionally robust CVaR collision constraint for one obstacle in the "condensed"
// formulation: one row per step i = 1..N,
//
//   G_i(c(p(i)), b(z_i)) [- sigma_i] <= 0,
//
// where G_i is the smooth conservative certified bound of core/risk/smoothed_certificate.h
// (B_i <= G_i <= B_i + gap), c_j = d_safe - ||p(i) - p_hat_j(i)||^2 are the sample losses at the
// planned position and b(z_i) = Phi^T c(z_i) is the embedding of the ball's centre c at the
// context z_i (core/risk/ball_centre.h: a distribution made from the CKME weights, or the CKME
// embedding itself), which depends on the planned positions p(1..i-1). The certificate (t, g0, w) is not a decision variable of the NLP: each row is
// evaluated by an inner barrier solve, warm-started from its previous solution. The exact
// Jacobian and Hessian come from the inner problem's implicit derivatives (smoothed_certificate.h)
// composed with the exact derivatives of c(p(i)) and of k(z_i). sigma_i is the L1 slack of the
// soft problem.
//
// The NLP then has CMPC's size (the lifted form adds r + 2 variables and 2m + 1 rows per step),
// and B's kinks at changes of the inner active set, which made the lifted form degenerate when
// every sample is safe, are smoothed away. The smoothing only ever tightens the constraint.
//
// Evaluations at one point are shared: values(), jacobianValues() and hessianValues() at the
// same x (Ipopt asks for all three) solve each step's inner problem once.
#include <vector>

#include "core/ocp/nlp.h"
#include "core/ocp/ocp_layout.h"
#include "core/predict/fitted_ckme.h"
#include "core/risk/ball_centre.h"
#include "core/risk/embedding_features.h"
#include "core/risk/reachable_support.h"
#include "core/risk/smoothed_certificate.h"

namespace drcmpc {

class DrCondensedConstraint final : public ConstraintSet {
 public:
  DrCondensedConstraint(const OcpLayout& layout, int obstacle, const CkmePredictor& predictor);
  std::string name() const override { return "dr_condensed[" + std::to_string(obstacle_) + "]"; }
  int rows() const override { return layout_.horizon; }
  // Squared safety distance d_safe [m^2], CVaR level alpha, radius per step (each > 0) and the
  // smoothing gap [m^2] (the largest excess of a row over the exact bound). Throws
  // std::invalid_argument on invalid values.
  void setParameters(double d_safe, double alpha, const Eigen::VectorXd& epsilon_per_step,
                     double gap);
  void resetWarmStart();
  // The ball's centre (default: the distribution, core/risk/ball_centre.h). Resets the steps'
  // warm starts.
  void setCentre(DrCentre centre);
  DrCentre centre() const { return centre_; }
  // The reachable support (core/risk/reachable_support.h): per step i, the cells (absolute
  // positions) added to the samples as support points, their features from `features`, and the
  // radius grown by the discretisation margin. An empty list of cells at a step leaves that
  // step on the samples alone. Resets the steps' warm starts. clearSupport() returns to the
  // samples (the paper's support).
  void setSupport(const std::vector<std::vector<SupportCell>>& cells,
                  const SupportGridOptions& options, const EmbeddingFeatureOptions& features);
  void clearSupport();
  // The exact certified bound's input at x on the same support as the rows: appends the cells'
  // losses at the planned position p(i) and zero nominal weight to `in` (which holds the
  // samples' losses, weights and features, and the radius), replaces the features by the
  // support's and adds the margin to the radius. Does nothing on the samples' support.
  void extendCertifiedInput(int i, const Eigen::Vector2d& position, CertifiedBoundInput& in) const;
  // The support points of step i beyond the samples (empty on the samples' support).
  const std::vector<SupportCell>& supportCells(int i) const;
  double supportMargin(int i) const;
  void bounds(Eigen::Ref<Eigen::VectorXd> lo, Eigen::Ref<Eigen::VectorXd> hi) const override;
  // A row whose inner problem has no minimiser (under the embedding centre: the ball holds no
  // distribution there) is NaN: the solver treats it as an evaluation error and shortens its
  // step.
  void values(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) const override;
  void jacobianStructure(std::vector<SparseEntry>& out) const override;
  void jacobianValues(const Eigen::VectorXd& x, double* vals) const override;
  void hessianStructure(std::vector<SparseEntry>& out) const override;
  void hessianValues(const Eigen::VectorXd& x, const Eigen::Ref<const Eigen::VectorXd>& lambda,
                     double* vals) const override;

  // Newton steps of the inner solves since the last call (a cost measure).
  int takeInnerSteps() const;

 private:
  // Step i's support beyond the samples, with the features over all of its points (samples
  // first).
  struct Support {
    std::vector<SupportCell> cells;
    Eigen::MatrixXd phi;
    double margin = 0.0;      // added to the radius
    bool cell_losses = true;  // the cells' largest losses (else the centres' losses)
  };
  // The loss of support point k beyond the samples at p, with its derivatives.
  double supportLoss(const Support& sup, int k, const Eigen::Vector2d& p,
                     Eigen::Vector2d* gradient = nullptr,
                     Eigen::Vector2d* hessian_diagonal = nullptr) const;
  struct Step {
    SmoothedCertificate certificate;
    Support support;
    BallCentre centre;     // over the support's features
    double epsilon = 0.0;  // the requested radius (the certificate's is epsilon + margin)
    Eigen::VectorXd at;    // the plan coordinates p(1..i) of the last solve
    bool solved = false, has_derivatives = false;
    Eigen::VectorXd grad;  // dG/d[p(1..i)]
    Eigen::MatrixXd hess;  // d2G/d[p(1..i)]^2
  };
  // Solves step i's inner problem at x unless it was solved there; with_derivatives also
  // computes its gradient and Hessian. False when the inner problem has no minimiser.
  bool evaluate(int i, const Eigen::VectorXd& x, bool with_derivatives) const;
  std::vector<int> blockIndices(int i) const;  // [px(1), py(1), ..., px(i), py(i)]

  OcpLayout layout_;
  int obstacle_;
  const CkmePredictor& predictor_;
  double d_safe_ = 0.5, alpha_ = 0.1, gap_ = 1e-3;
  DrCentre centre_ = DrCentre::Distribution;
  mutable std::vector<Step> steps_;
  mutable int inner_steps_ = 0;
  mutable Eigen::VectorXd plan_, context_, kernel_, losses_, weights_;
  mutable Eigen::MatrixXd cell_hessian_;  // per cell: the diagonal of d2 cbar / dp(i)2
  mutable Eigen::MatrixXd kernel_jacobian_, kernel_hessian_, loss_jacobian_, weights_jacobian_;
};

}  // namespace drcmpc
