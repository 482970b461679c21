#pragma once
// Input length scale of the CKME's RBF kernel (docs/problem.md section 4.4): by maximising the GP
// log marginal likelihood (what the paper's scikit-learn GaussianProcessRegressor does), or by
// the median heuristic.
//
// GP model. The C = 2 output columns y_c of the n rows (Z, Y) are independent GP outputs that
// share the kernel and the noise-to-signal ratio g, each with its own amplitude s_c^2:
//   y_c ~ N(0, s_c^2 A),   A = K_l + g I,   (K_l)_ab = exp(-D_ab / (2 l^2)),  D_ab = ||z_a -
//   z_b||^2
// (scikit-learn's ConstantKernel * RBF + WhiteKernel per output, with the noise a fixed fraction
// of the amplitude). The amplitudes have closed-form maximisers s_c^2 = q_c / n, with
// q_c = y_c^T A^{-1} y_c, and are profiled out:
//   L(l, g) = sum_c [ -n/2 log(q_c / n) ] - C/2 log|A| - n C/2 (1 + log 2 pi).
// Derivatives, with theta = log l, dK/dtheta = K .* D / l^2, alpha_c = A^{-1} y_c and
// w_c = 1 / (2 s_c^2) = n / (2 q_c) (envelope theorem: the profiled s_c add nothing):
//   dL/dtheta = sum_c w_c alpha_c^T (dK/dtheta) alpha_c - C/2 tr(A^{-1} dK/dtheta)
//   dL/dlog g = g [ sum_c w_c alpha_c^T alpha_c - C/2 tr(A^{-1}) ].
// Output columns that are identically zero (an obstacle that never moved sideways) carry no
// information and are left out (their q_c = 0 would make log q_c = -inf).
//
// Noise: g is estimated with l by default (maximum likelihood), or fixed. Measured on the
// fixture's interaction data (docs/design.md, "Training"), the estimated noise gave the lowest
// held-out CKME error in every case tried: fixing g at the CKME's own N_s lambda gave 7-30%
// larger errors, scikit-learn's bare-RBF defaults (unit amplitude, alpha = 1e-10) 14-54%, the
// median heuristic 19-79%. The paper's context does not hold the obstacle's velocity, so the
// outputs are a noisy function of z; a likelihood forced to (nearly) interpolate describes that
// noise rather than the function the CKME can learn. The CKME keeps its own lambda: g only shapes
// the length scale.
//
// Optimisation: l by a grid of grid_points values of theta in [l_med / span, l_med * span]
// (l_med the median heuristic), then golden-section search in the cells next to the best grid
// point, to `tolerance` in theta: robust to several local maxima (the grid picks the basin).
// At each l the noise is maximised exactly on its own: with K = Q T Q^T (Householder
// tridiagonalisation, once per l), A = Q (T + g I) Q^T, so log|A| and q_c come from an O(n)
// LDL^T of the tridiagonal T + g I for every g; log g is searched the same way (grid, golden
// section) in [min_noise_ratio, max_noise_ratio]. A maximum on an edge is returned and flagged.
#include <Eigen/Dense>
#include <optional>
#include <string>

namespace drcmpc {

enum class LengthScaleMethod { MarginalLikelihood, MedianHeuristic };

const char* toString(LengthScaleMethod m);

struct GpLengthScaleOptions {
  // g = sigma_n^2 / s_c^2 in A = K + g I: empty = estimated with l (default), else fixed.
  std::optional<double> noise_ratio;
  double min_noise_ratio = 1e-8;  // range of the estimated g
  double max_noise_ratio = 1e2;
  // true: the amplitudes s_c^2 are profiled out as above. false: s_c = 1, scikit-learn's bare
  // RBF kernel, L = sum_c -q_c / 2 - C/2 log|A| - n C/2 log 2 pi, w_c = 1/2 (with noise_ratio =
  // 1e-10 this is GaussianProcessRegressor(kernel=RBF()) with its default alpha).
  bool profile_amplitudes = true;
  // The grid over l spans [l_med / span, l_med * span] in log-equal steps.
  double span = 30.0;
  int grid_points = 17;
  double tolerance = 1e-2;  // on log l (and log g) at the end of the golden-section searches

  // False (with a message naming the field) when an option is out of range.
  bool isValid(std::string* error) const;
};

struct GpMarginalLikelihood {
  double value = 0.0;         // L(l, g) above
  double d_log_length = 0.0;  // dL / dlog l
  double d_log_noise = 0.0;   // dL / dlog g
};

// L and its derivatives at (l, g), by a dense Cholesky factor of A (the reference the optimiser's
// tridiagonal form is tested against). opt supplies profile_amplitudes only. Throws
// std::invalid_argument on mismatched or non-finite data, or when A is not positive definite.
GpMarginalLikelihood gpLogMarginalLikelihood(const Eigen::MatrixXd& Z, const Eigen::MatrixXd& Y,
                                             double length_scale, double noise_ratio,
                                             const GpLengthScaleOptions& opt = {});

struct LengthScaleFit {
  double length_scale = 1.0;
  double noise_ratio = 0.0;              // g at the maximum (0 for the median heuristic)
  double log_marginal_likelihood = 0.0;  // L there (0 for the median heuristic)
  int evaluations = 0;                   // length scales tried (one tridiagonalisation each)
  bool at_grid_edge = false;             // l lies on the edge of its grid
  bool noise_at_bound = false;           // the estimated g lies on the edge of its range
  // L does not depend on l (all inputs equal, or every output column zero): the median
  // heuristic was returned instead.
  bool fell_back_to_median = false;
};

// The maximiser of L, as above. Z and Y must have the same rows (>= 2).
LengthScaleFit maximiseGpMarginalLikelihood(const Eigen::MatrixXd& Z, const Eigen::MatrixXd& Y,
                                            const GpLengthScaleOptions& opt = {});

// Median heuristic l = sqrt(0.5 median_{a<b} ||x_a - x_b||^2) (core/predict/rbf_kernel.h), with
// a fallback where that median is 0 (more than half of the pairs coincide, e.g. the residuals of
// obstacles that moved at constant velocity): sqrt(0.5 mean of the non-zero squared distances),
// so the kernel still separates the rows that differ. When every row is the same, the Gram matrix
// is all ones for any l and kDegenerateLengthScale is returned.
inline constexpr double kDegenerateLengthScale = 1.0;
double medianHeuristic(const Eigen::MatrixXd& X);

// Dispatch on the method (the median heuristic ignores Y).
LengthScaleFit fitInputLengthScale(LengthScaleMethod method, const Eigen::MatrixXd& Z,
                                   const Eigen::MatrixXd& Y, const GpLengthScaleOptions& opt = {});

}  // namespace drcmpc
