#pragma once
// Radial basis function kernel  k(a, b) = exp(-||a - b||^2 / (2 l^2)).
//
// For a query z against the rows Z_j of a dataset (docs/problem.md section 4.4):
//   k_j(z)        = exp(-||z - Z_j||^2 / (2 l^2))
//   dk_j/dz       = -k_j (z - Z_j) / l^2
//   d2k_j/dz2     =  k_j [ (z - Z_j)(z - Z_j)^T / l^4 - I / l^2 ]
// The Hessian is only ever needed contracted with coefficients c_j (the OCP's Lagrangian), so
// weightedHessian returns sum_j c_j d2k_j/dz2 without forming m separate matrices.
#include <Eigen/Dense>

namespace drcmpc {

class RbfKernel {
 public:
  explicit RbfKernel(double length_scale = 1.0) : l_(length_scale) {}
  double lengthScale() const { return l_; }

  double operator()(const Eigen::Ref<const Eigen::VectorXd>& a,
                    const Eigen::Ref<const Eigen::VectorXd>& b) const {
    return std::exp(-(a - b).squaredNorm() / (2.0 * l_ * l_));
  }
  // Gram matrix of the rows of X.
  Eigen::MatrixXd gram(const Eigen::MatrixXd& X) const;
  // k(z) against the rows of Z, into k (size m).
  void vector(const Eigen::MatrixXd& Z, const Eigen::Ref<const Eigen::VectorXd>& z,
              Eigen::VectorXd& k) const;
  // G = dk/dz (m x d), given k from vector().
  void jacobian(const Eigen::MatrixXd& Z, const Eigen::Ref<const Eigen::VectorXd>& z,
                const Eigen::VectorXd& k, Eigen::MatrixXd& G) const;
  // H = sum_j c_j d2k_j/dz2 (d x d), given k from vector().
  void weightedHessian(const Eigen::MatrixXd& Z, const Eigen::Ref<const Eigen::VectorXd>& z,
                       const Eigen::VectorXd& k, const Eigen::Ref<const Eigen::VectorXd>& c,
                       Eigen::MatrixXd& H) const;

 private:
  double l_;
};

// Median heuristic l = sqrt(0.5 median_{i<j} ||x_i - x_j||^2) (docs/problem.md section 4.4); 1 for
// fewer than two distinct rows so that callers never divide by zero.
double medianHeuristicLengthScale(const Eigen::MatrixXd& X);

}  // namespace drcmpc
