#pragma once
// Training-point search (docs/problem.md section 4.5): choose the N_s
// pairs S of a step's dataset (Z, P) that minimise the mean squared error of the CKME's mean
// prediction on the rest of the data,
//   J(S) = 1/|E \ S| sum_{e in E \ S} || P_e - W_S^T k_S(z_e) ||^2,
//   W_S  = (K_SS + N_s lambda I)^{-1} P_S,   k_S(z)_j = exp(-||z - Z_j||^2 / (2 l^2)).
// In either output form the world-frame prediction is base_i + W_S^T k_S(z) and the truth is
// base_i + P_e, so J is the squared prediction error in metres^2.
//
// S is drawn from the `pool` rows; E (`evaluation`, usually a seeded subsample of the pool so that
// the cost per evaluation is bounded) is where J is measured, without the members of S (a
// training point predicts itself almost exactly and would flatter J). Held-out test rows must
// be in neither: the caller keeps them apart (trainer/ckme_fit.h holds out whole episodes).
//
// Method: `restarts` stochastic local searches from random subsets, `budget` evaluations of J in
// all. A move swaps one member of S (uniform) for one non-member; it is kept when J decreases
// (first improvement). Half of the proposed newcomers are uniform over the pool, half are
// evaluation rows drawn with probability proportional to their current squared error: a point
// that the current subset predicts badly is the likeliest to help when it joins (measured: J
// 3-8% lower for the same budget than uniform proposals alone; the held-out error is the same
// within 2%, the rest of the gain fitting the evaluation sample itself). One evaluation
// costs O(|E| (d + N_s) + N_s^3): the newcomer's kernel column against E, a Cholesky factor of
// the N_s x N_s system and the predictions; no |pool| x |E| matrix is ever formed.
#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

namespace drcmpc {

struct SubsetSearchOptions {
  int samples = 8;                  // N_s
  double lambda = 1e-4;             // CKME regulariser (N_s lambda on the diagonal)
  double input_length_scale = 1.0;  // l of the input RBF kernel
  int restarts = 4;                 // independent local searches from random subsets
  int budget = 2000;                // evaluations of J over all restarts (>= restarts)
  std::uint64_t seed = 1;

  // False (with a message naming the field) when an option is out of range.
  bool isValid(std::string* error) const;
};

struct SubsetSearchResult {
  std::vector<int> rows;   // N_s rows of (Z, P), ascending
  double objective = 0.0;  // J(rows)
  int evaluations = 0;     // of J
  int accepted_swaps = 0;
};

// Rows are indices into Z and P. Requires |pool| >= N_s and |E \ S| >= 1 for every S (i.e.
// evaluation rows that are not pool rows, or |evaluation| > N_s). Throws std::invalid_argument
// with the reason otherwise. Same inputs and seed => same result.
SubsetSearchResult searchTrainingSubset(const Eigen::MatrixXd& Z, const Eigen::MatrixXd& P,
                                        const std::vector<int>& pool,
                                        const std::vector<int>& evaluation,
                                        const SubsetSearchOptions& opt);

// Mean over the rows of (Z_eval, P_eval) of ||P_e - W^T k(z_e)||^2 for the CKME trained on
// (Z_train, P_train), computed through the planner's own operator (core/predict/ckme_step.h).
double ckmeMeanSquaredError(const Eigen::MatrixXd& Z_train, const Eigen::MatrixXd& P_train,
                            double input_length_scale, double lambda, const Eigen::MatrixXd& Z_eval,
                            const Eigen::MatrixXd& P_eval);

// The baseline the search must beat: the median, over `count` subsets of N_s pool rows drawn
// uniformly (seeded), of ckmeMeanSquaredError on the `test` rows.
double medianRandomSubsetMse(const Eigen::MatrixXd& Z, const Eigen::MatrixXd& P,
                             const std::vector<int>& pool, const std::vector<int>& test, int count,
                             const SubsetSearchOptions& opt);

// Rows of M in the given order.
Eigen::MatrixXd selectRows(const Eigen::MatrixXd& M, const std::vector<int>& rows);

}  // namespace drcmpc
