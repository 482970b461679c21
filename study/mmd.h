#pragma once
// Empirical maximum mean discrepancy between two samples X = {x_1..x_n}, Y = {y_1..y_m} (rows of
// two matrices, same dimension) under the RBF kernel k(a, b) = exp(-||a - b||^2 / (2 l^2)), the
// statistic of the paper's tab:divergence:
//
//   biased (V-statistic), >= 0, defined for n, m >= 1:
//     MMD_b^2 = 1/n^2 sum_{i,j} k(x_i, x_j) + 1/m^2 sum_{i,j} k(y_i, y_j)
//               - 2/(n m) sum_{i,j} k(x_i, y_j)
//   unbiased (U-statistic), may be < 0, needs n, m >= 2:
//     MMD_u^2 = 1/(n(n-1)) sum_{i!=j} k(x_i, x_j) + 1/(m(m-1)) sum_{i!=j} k(y_i, y_j)
//               - 2/(n m) sum_{i,j} k(x_i, y_j)
//
// MMD_b = sqrt(MMD_b^2) is a distance between the two empirical distributions: 0 for identical
// samples. The bandwidth l is the caller's (the study takes the median heuristic over the pooled
// samples, core/predict/rbf_kernel.h, so that every entry of one table uses one kernel).
#include <Eigen/Dense>
#include <optional>

namespace drcmpc {

struct MmdEstimate {
  int n = 0, m = 0;
  double length_scale = 1.0;
  double mmd2_biased = 0.0;
  double mmd_biased = 0.0;
  std::optional<double> mmd2_unbiased;  // none when n < 2 or m < 2
};

// Throws std::invalid_argument when a sample is empty, the dimensions differ or l <= 0.
MmdEstimate empiricalMmd(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y, double length_scale);

}  // namespace drcmpc
