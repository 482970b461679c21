#pragma once
// The centre of a step's MMD ball (docs/robustness.md, "The dial"), as a function of the CKME's
// kernel vector k(z) at the step's context.
//
// The CKME's sample weights beta(z) = a + A^T k(z) sum to one but have entries of either sign, so
// the CKME embedding is not a probability distribution, and a ball around it holds none at small
// radii. Two centres:
//
//   distribution  c(z) = the Euclidean projection of beta(z) onto the probability simplex on
//                 the samples (the default). A ball of any radius >= 0 around it holds it, so the
//                 balls are nested in epsilon, the worst-case CVaR is non-decreasing in epsilon
//                 and at epsilon = 0 it is the centre's own CVaR: epsilon is the radius asked,
//                 with nothing added.
//   embedding     c(z) = beta(z), the paper's centre. The planner then widens the radius by the
//                 distance to the nearest distribution so that the ball is not empty.
//
// The projection is max(beta - tau, 0) with tau such that the entries sum to one; on the set S of
// positive entries it is affine, c_S = (I - 1 1^T / |S|) beta_S + 1 / |S|, so with features Phi
// the centre's embedding b = Phi^T c is affine in k wherever S does not change:
//
//   b = e + M^T k,   M = A_S (I - 1 1^T / |S|) Phi_S   (N_s x r),   e = b - M^T k,
//
// continuous everywhere (the projection is 1-Lipschitz) and with exact derivatives away from the
// measure-zero set where S changes. The rows' derivative code uses (e, M) exactly as it uses the
// embedding's constant maps.
#include <Eigen/Dense>
#include <string>

#include "core/predict/ckme_step.h"

namespace drcmpc {

enum class DrCentre { Distribution, Embedding };
const char* toString(DrCentre c);  // distribution | embedding
// The inverse of toString; std::invalid_argument for another name.
DrCentre drCentreFromName(const std::string& name);

// The distribution centre's weights for sample weights beta (the projection above).
Eigen::VectorXd distributionCentre(const Eigen::VectorXd& beta);

class BallCentre {
 public:
  BallCentre() = default;
  // phi: features over the support, its first `samples` rows the DR samples (the virtual one
  // last, when virtual_sample), any further rows support points that carry no nominal weight.
  BallCentre(const CkmeStep& step, bool virtual_sample, const Eigen::MatrixXd& phi);

  // The centre's embedding b and its maps at kernel vector k: b = e + M^T k, d b / d k = M^T.
  void evaluate(DrCentre centre, const Eigen::VectorXd& k) const;
  const Eigen::VectorXd& b() const { return b_; }
  const Eigen::VectorXd& e() const { return e_; }
  const Eigen::MatrixXd& M() const { return M_; }

 private:
  Eigen::VectorXd a_;      // sample weights beta = a + A^T k (m)
  Eigen::MatrixXd A_;      // N_s x m
  Eigen::MatrixXd phi_;    // the support's features (rows: samples first)
  Eigen::VectorXd e_emb_;  // the embedding's constant maps
  Eigen::MatrixXd M_emb_;
  mutable Eigen::VectorXd beta_, b_, e_;
  mutable Eigen::MatrixXd M_, centred_;
};

}  // namespace drcmpc
