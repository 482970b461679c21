#pragma once
// Central finite differences against the sets' exact derivatives: the Jacobian of every
// constraint set, the gradient of every cost, and the Hessian of the Lagrangian
// obj_factor * f + lambda^T g, the last by differencing the exact gradient of the Lagrangian.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "core/ocp/nlp.h"

namespace drcmpc::test {

inline Eigen::MatrixXd denseJacobian(const Nlp& nlp, const Eigen::VectorXd& x) {
  std::vector<double> v(nlp.jacobianStructure().size());
  nlp.jacobianValues(x, v.data());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nlp.constraints(), nlp.variables());
  for (size_t k = 0; k < v.size(); ++k)
    J(nlp.jacobianStructure()[k].row, nlp.jacobianStructure()[k].col) += v[k];
  return J;
}

inline Eigen::MatrixXd denseHessian(const Nlp& nlp, const Eigen::VectorXd& x, double of,
                                    const Eigen::VectorXd& lambda) {
  std::vector<double> v(nlp.hessianStructure().size());
  nlp.hessianValues(x, of, lambda, v.data());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nlp.variables(), nlp.variables());
  for (size_t k = 0; k < v.size(); ++k) {
    const auto& e = nlp.hessianStructure()[k];
    H(e.row, e.col) += v[k];
    if (e.row != e.col) H(e.col, e.row) += v[k];
  }
  return H;
}

// Gradient of the Lagrangian with exact first derivatives.
inline Eigen::VectorXd lagrangianGradient(const Nlp& nlp, const Eigen::VectorXd& x, double of,
                                          const Eigen::VectorXd& lambda) {
  Eigen::VectorXd g(nlp.variables());
  nlp.gradient(x, g);
  return of * g + denseJacobian(nlp, x).transpose() * lambda;
}

// Relative-or-absolute closeness, reporting the worst entry.
inline void expectClose(const Eigen::MatrixXd& exact, const Eigen::MatrixXd& fd, double tol,
                        const std::string& what) {
  ASSERT_EQ(exact.rows(), fd.rows());
  ASSERT_EQ(exact.cols(), fd.cols());
  double worst = 0.0;
  Eigen::Index wr = 0, wc = 0;
  for (Eigen::Index r = 0; r < exact.rows(); ++r)
    for (Eigen::Index c = 0; c < exact.cols(); ++c) {
      const double err = std::abs(exact(r, c) - fd(r, c)) / (1.0 + std::abs(fd(r, c)));
      if (err > worst) {
        worst = err;
        wr = r;
        wc = c;
      }
    }
  EXPECT_LT(worst, tol) << what << ": worst entry (" << wr << ", " << wc << ") exact "
                        << exact(wr, wc) << " vs finite difference " << fd(wr, wc);
}

// hessian_tol: the finite-difference Hessian differences gradients, so its error is the
// gradients' rounding over h; sets whose values come from an inner solve (the condensed DR rows)
// carry that solve's accuracy, and may need more (each caller says why).
inline void checkNlpDerivatives(const Nlp& nlp, const Eigen::VectorXd& x, unsigned seed,
                                const std::string& what, double hessian_tol = 1e-5) {
  const double h = 1e-6;
  const int n = nlp.variables(), m = nlp.constraints();
  std::srand(seed);
  const Eigen::VectorXd lambda = Eigen::VectorXd::Random(m);
  const double of = 0.7;
  // Jacobian and gradient.
  Eigen::MatrixXd Jfd(m, n);
  Eigen::VectorXd gfd(n), gp(m), gm(m);
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    nlp.constraintValues(xp, gp);
    nlp.constraintValues(xm, gm);
    Jfd.col(k) = (gp - gm) / (2 * h);
    gfd[k] = (nlp.objective(xp) - nlp.objective(xm)) / (2 * h);
  }
  expectClose(denseJacobian(nlp, x), Jfd, 1e-6, what + " Jacobian");
  Eigen::VectorXd grad(n);
  nlp.gradient(x, grad);
  expectClose(grad, gfd, 1e-6, what + " cost gradient");
  // Hessian of the Lagrangian.
  Eigen::MatrixXd Hfd(n, n);
  for (int k = 0; k < n; ++k) {
    Eigen::VectorXd xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    Hfd.col(k) =
        (lagrangianGradient(nlp, xp, of, lambda) - lagrangianGradient(nlp, xm, of, lambda)) /
        (2 * h);
  }
  expectClose(denseHessian(nlp, x, of, lambda), Hfd, hessian_tol, what + " Lagrangian Hessian");
}

}  // namespace drcmpc::test
