#pragma once
// DR certificate instances shared by the exact bound's tests and the smoothed bound's: obstacle
// samples on a jittered grid, RBF features of the kinds the planner uses (Cholesky, r = m, and
// Nystrom, r < m), losses at a vehicle position, and the planner-like instances built from them.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "core/risk/certified_bound.h"

namespace drcmpc::test {

// RBF Gram matrix k(a, b) = exp(-|a - b|^2 / (2 l^2)) between the rows of A and B.
inline Eigen::MatrixXd gram(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double l) {
  Eigen::MatrixXd K(A.rows(), B.rows());
  for (int i = 0; i < A.rows(); ++i)
    for (int j = 0; j < B.rows(); ++j)
      K(i, j) = std::exp(-(A.row(i) - B.row(j)).squaredNorm() / (2 * l * l));
  return K;
}

// f = sum_i a_i k(., x_i) has f(x_j) = (K a)_j and ||f||^2 = a^T K a; with K = L L^T and
// w = L^T a, f_j = L.row(j) w and ||f|| = ||w||: Phi = L.
inline Eigen::MatrixXd choleskyFeatures(const Eigen::MatrixXd& pts, double l) {
  return Eigen::LLT<Eigen::MatrixXd>(gram(pts, pts, l)).matrixL();
}

// Nystrom features on inducing points Z: Phi = K_xZ L_Z^{-T} with K_ZZ = L_Z L_Z^T, again with
// f_j = Phi_j w and ||f|| = ||w|| for f in the span of k(., z_i).
inline Eigen::MatrixXd nystromFeatures(const Eigen::MatrixXd& pts, const Eigen::MatrixXd& z,
                                       double l) {
  const Eigen::MatrixXd lz = Eigen::LLT<Eigen::MatrixXd>(gram(z, z, l)).matrixL();
  const Eigen::MatrixXd kxz = gram(pts, z, l);
  return lz.triangularView<Eigen::Lower>().solve(kxz.transpose()).transpose();
}

// Obstacle sample positions on a jittered grid with the given spacing [m].
inline Eigen::MatrixXd samplePositions(int m, double spacing, std::mt19937& rng) {
  std::uniform_real_distribution<double> jitter(-0.2 * spacing, 0.2 * spacing);
  const int side = static_cast<int>(std::ceil(std::sqrt(double(m))));
  Eigen::MatrixXd p(m, 2);
  for (int j = 0; j < m; ++j) {
    p(j, 0) = spacing * (j % side) + jitter(rng);
    p(j, 1) = spacing * (j / side) + jitter(rng);
  }
  return p;
}

// c_j = d_safe - ||p - p_hat_j||^2 [m^2].
inline Eigen::VectorXd losses(const Eigen::Vector2d& p, const Eigen::MatrixXd& samples,
                              double d_safe) {
  Eigen::VectorXd c(samples.rows());
  for (int j = 0; j < samples.rows(); ++j)
    c(j) = d_safe - (p.transpose() - samples.row(j)).squaredNorm();
  return c;
}

// A realistic instance: m samples 0.5 m apart, Cholesky features (r = m) with length scale 0.5,
// the vehicle 1.5 m from the cloud's centre, d_safe = 0.5 m^2.
inline CertifiedBoundInput realistic(int m, std::mt19937& rng, double eps, double alpha) {
  CertifiedBoundInput in;
  const Eigen::MatrixXd pts = samplePositions(m, 0.5, rng);
  const Eigen::Vector2d centre = pts.colwise().mean().transpose();
  in.c = losses(centre + Eigen::Vector2d(1.2, 0.9), pts, 0.5);
  in.phi = choleskyFeatures(pts, 0.5);
  std::uniform_real_distribution<double> u(0.5, 1.5);
  in.beta.resize(m);
  for (int j = 0; j < m; ++j) in.beta(j) = u(rng);
  in.beta /= in.beta.sum();
  in.epsilon = eps;
  in.alpha = alpha;
  return in;
}

// Instances the planner produces: m = 9 with r = 9, and m = 65 with r = 20 Nystrom features.
inline std::vector<CertifiedBoundInput> plannerInstances() {
  std::mt19937 rng(21);
  std::vector<CertifiedBoundInput> out;
  for (double eps : {0.01, 0.1, 0.5})
    for (double alpha : {0.05, 0.2}) out.push_back(realistic(9, rng, eps, alpha));
  std::uniform_int_distribution<int> pick(0, 64);
  for (double eps : {0.02, 0.2}) {
    CertifiedBoundInput in;
    const Eigen::MatrixXd pts = samplePositions(65, 0.3, rng);
    Eigen::MatrixXd z(20, 2);
    for (int i = 0; i < 20; ++i) z.row(i) = pts.row(pick(rng));
    in.phi = nystromFeatures(pts, z, 0.5);
    in.c = losses(pts.colwise().mean().transpose() + Eigen::Vector2d(1.5, -0.5), pts, 0.5);
    in.beta = Eigen::VectorXd::Constant(65, 1.0 / 65);
    in.epsilon = eps;
    in.alpha = 0.1;
    out.push_back(in);
  }
  return out;
}

}  // namespace drcmpc::test
