#pragma once
// A well-posed parametrisation of the RKHS function f in the DR-CVaR reformulation
// (paper after_approx; docs/problem.md section 5.3).
//
// The reformulation needs f's values at the sample outputs, (K_X gamma)_j, and its norm
// ||f||_H = sqrt(gamma^T K_X gamma). K_X is numerically singular, so gamma is not identifiable and
// Ipopt drifts along its null space. With the eigendecomposition K_X = U diag(s) U^T we keep the
// r eigenpairs with s_k >= rel_tol * s_max (at most max_rank) and write
//
//   gamma = U_r diag(s_r)^{-1/2} w   =>   (K_X gamma) = Phi w,  Phi = U_r diag(s_r)^{1/2},
//                                        ||f||_H = ||w||_2   (exactly, no jitter)
//
// Every such f is a genuine RKHS function, so the constraint still implies the DR-CVaR bound: the
// restriction to the leading eigen-directions only shrinks the set of certificates (conservative,
// never optimistic). Phi has full column rank, so w is unique. The Jacobian has N_s * r
// non-zeros with r bounded by the output kernel's effective rank, not N_s.
#include <Eigen/Dense>

namespace drcmpc {

struct EmbeddingFeatureOptions {
  double rel_tol = 1e-4;  // keep eigenvalues >= rel_tol * largest
  int max_rank = 12;      // cap on r; bounds the per-sample Jacobian row length
};

// Phi (m x r) with Phi Phi^T approximating K_X from below (dropped eigenvalues only).
Eigen::MatrixXd embeddingFeatures(const Eigen::MatrixXd& K_X, const EmbeddingFeatureOptions& opt);

}  // namespace drcmpc
