#pragma once
// The MMD radius epsilon_i of one step, by a bootstrap of the CKME (docs/problem.md section 5.6).
//
// Resample b draws N_s indices r_1..r_Ns of the training pairs with replacement and refits
//   beta_b(z) = (K_rr + N_s lambda I)^{-1} k_r(z).
// Both embeddings live on the original samples: a resampled pair is a copy of an original one,
// so mu_b = sum_a beta_b,a phi(y_{r_a}) = sum_k w_k phi(y_k) with w_k = sum_{a: r_a = k} beta_b,a,
// and the RKHS distance in the output kernel's space is
//   ||mu - mu_b|| = sqrt(d^T K_Y d),   d = beta(z) - w_b(z),
//   (K_Y)_jk = exp(-||y_j - y_k||^2 / (2 l_out^2)),
// which equals sqrt(b^T K_Y b - 2 b^T K_YY' b' + b'^T K_Y' b') over the resampled outputs y'.
// In the residual_cv form the planner's embedding carries the virtual sample at residual 0 with
// mass 1 - sum_j beta_j (core/predict/fitted_ckme.h), so d gets the entry -sum_j d_j on that
// sample and K_Y covers it: epsilon is calibrated for the embedding the DR constraint uses.
//
// Aggregation: pooled. epsilon = the conf-quantile of all B x h distances (resample b, held-out
// context c). One radius serves every query context, so it should cover the distance at a
// context drawn like the planner's queries with probability conf; the pooled quantile estimates
// exactly that. Averaging over contexts first would estimate a quantile of the mean distance,
// which hides the contexts where the fit is least stable (the far ones) and so under-covers.
//
// Centre. The planner's ball is centred at a distribution made from the CKME weights by default
// (core/risk/ball_centre.h), so with centre "distribution" both embeddings are replaced by their
// centres before the distance is taken: d = c(beta) - c(w_b), each the simplex projection of the
// completed weights. The radius is then calibrated in the ball's own geometry and around its own
// centre. Centre "embedding" keeps the paper's distance between the embeddings themselves.
// The quantile is the inverse empirical CDF (the smallest distance v with F(v) >= conf): for
// fixed draws it is non-decreasing in conf, and with the same seed the draws do not depend on
// conf, so a higher confidence never gives a smaller radius.
#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

#include "core/predict/ckme_model.h"
#include "core/risk/ball_centre.h"

namespace drcmpc {

struct EpsilonBootstrapOptions {
  int resamples = 200;  // B
  std::uint64_t seed = 1;
  DrCentre centre = DrCentre::Distribution;

  // False (with a message naming the field) when an option is out of range.
  bool isValid(std::string* error) const;
};

// The distances for given resamples, with everything that does not depend on the resample
// (K_Z, k(z_c), beta(z_c), K_Y) formed once.
class EmbeddingBootstrap {
 public:
  // Throws std::invalid_argument on mismatched dimensions or a non-positive lambda.
  EmbeddingBootstrap(const CkmeStepData& step, double lambda, CkmeOutput output,
                     const Eigen::MatrixXd& held_out_contexts,
                     DrCentre centre = DrCentre::Distribution);
  int samples() const { return static_cast<int>(Kss_.rows()); }
  // ||mu(z_c) - mu_r(z_c)|| for every held-out context c, for the refit on the pairs
  // r_1..r_Ns (indices into the step's pairs, repeats allowed).
  Eigen::RowVectorXd distances(const std::vector<int>& r) const;

 private:
  Eigen::MatrixXd Kss_, Khs_, beta_, Ky_;
  double ridge_;
  bool virtual_sample_;
  DrCentre centre_;
};

// B x h distances ||mu(z_c) - mu_b(z_c)|| for the rows z_c of held_out_contexts (h >= 1, each
// of the step's context dimension). Throws std::invalid_argument on mismatched dimensions.
Eigen::MatrixXd bootstrapEmbeddingDistances(const CkmeStepData& step, double lambda,
                                            CkmeOutput output,
                                            const Eigen::MatrixXd& held_out_contexts,
                                            const EpsilonBootstrapOptions& opt = {});

// Inverse empirical CDF at conf in (0, 1]: the ceil(conf n)-th smallest value.
double empiricalQuantile(const Eigen::MatrixXd& values, double conf);

// empiricalQuantile(bootstrapEmbeddingDistances(...), conf).
double calibrateEpsilon(const CkmeStepData& step, double lambda, CkmeOutput output,
                        const Eigen::MatrixXd& held_out_contexts, double conf,
                        const EpsilonBootstrapOptions& opt = {});

}  // namespace drcmpc
