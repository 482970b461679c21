// The certified DR-CVaR bound against independent computations: the closed-form CVaR when the
// ball is a point, the worst sample when the ball holds the whole simplex, and a brute-force
// search of the dual over a grid of the simplex.
#include "core/risk/certified_bound.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/predict/rbf_kernel.h"

namespace drcmpc {
namespace {

// Features of an RBF Gram matrix over 2-D points (as the planner builds them).
Eigen::MatrixXd features(const Eigen::MatrixXd& pts, double l) {
  Eigen::MatrixXd K = RbfKernel(l).gram(pts);
  return Eigen::LLT<Eigen::MatrixXd>(K).matrixL();
}

Eigen::MatrixXd threePoints() {
  Eigen::MatrixXd p(3, 2);
  p << 0.0, 0.0, 0.6, 0.1, 0.2, 0.7;
  return p;
}

TEST(CertifiedBound, DiscreteCvarHandExample) {
  // Values 1, 2, 3 with probabilities 0.5, 0.3, 0.2; alpha = 0.3: the worst 30% is the mass 0.2
  // at 3 and 0.1 of the mass at 2, so CVaR = (0.2 * 3 + 0.1 * 2) / 0.3 = 0.8 / 0.3 = 2.6667.
  const Eigen::Vector3d c(1.0, 2.0, 3.0), mu(0.5, 0.3, 0.2);
  EXPECT_NEAR(discreteCvar(c, mu, 0.3), 0.8 / 0.3, 1e-12);
}

TEST(CertifiedBound, ZeroRadiusIsTheNominalCvar) {
  CertifiedBoundInput in;
  in.c = Eigen::Vector3d(-2.0, 0.3, -0.5);
  in.beta = Eigen::Vector3d(0.5, 0.2, 0.3);
  in.phi = features(threePoints(), 0.5);
  in.epsilon = 0.0;
  in.alpha = 0.1;
  const CertifiedBoundResult r = certifiedBound(in);
  ASSERT_TRUE(r.bounded);
  EXPECT_NEAR(r.bound, discreteCvar(in.c, in.beta, in.alpha), 1e-6);
}

TEST(CertifiedBound, HugeRadiusIsTheWorstSample) {
  CertifiedBoundInput in;
  in.c = Eigen::Vector3d(-2.0, 0.3, -0.5);
  in.beta = Eigen::Vector3d(0.5, 0.2, 0.3);
  in.phi = features(threePoints(), 0.5);
  in.epsilon = 100.0;
  const CertifiedBoundResult r = certifiedBound(in);
  EXPECT_NEAR(r.bound, 0.3, 1e-6);  // a point mass on the sample with c = 0.3
}

TEST(CertifiedBound, MatchesBruteForceDual) {
  CertifiedBoundInput in;
  in.c = Eigen::Vector3d(-1.2, 0.4, -0.1);
  in.beta = Eigen::Vector3d(0.6, 0.1, 0.3);
  in.phi = features(threePoints(), 0.5);
  in.alpha = 0.2;
  for (double eps : {0.05, 0.15, 0.3}) {
    in.epsilon = eps;
    const CertifiedBoundResult r = certifiedBound(in);
    double best = -1e300;
    const int n = 1000;  // grid step 1e-3 on the simplex
    for (int a = 0; a <= n; ++a)
      for (int b = 0; a + b <= n; ++b) {
        const Eigen::Vector3d mu(a / double(n), b / double(n), (n - a - b) / double(n));
        if ((in.phi.transpose() * (mu - in.beta)).norm() <= eps)
          best = std::max(best, discreteCvar(in.c, mu, in.alpha));
      }
    // Weak duality: the primal bound is never below a feasible dual value; the grid's 1e-3
    // resolution times the losses' spread (1.6) over alpha (0.2) bounds the gap to ~1e-2.
    EXPECT_GE(r.bound, best - 1e-6) << "eps " << eps;
    EXPECT_NEAR(r.bound, best, 2e-2) << "eps " << eps;
  }
}

TEST(CertifiedBound, EmptyBallIsVacuous) {
  CertifiedBoundInput in;
  in.c = Eigen::Vector3d(-1.0, 0.4, -0.1);
  in.beta = Eigen::Vector3d(0.2, 0.1, 0.1);  // sums to 0.4: far from every distribution
  in.phi = features(threePoints(), 0.5);
  in.epsilon = 1e-3;
  const CertifiedBoundResult r = certifiedBound(in);
  EXPECT_FALSE(r.bounded);
  EXPECT_TRUE(std::isinf(r.bound) && r.bound < 0);
}

TEST(CertifiedBound, InvalidInputsThrow) {
  CertifiedBoundInput in;
  in.c = Eigen::Vector3d(-1.0, 0.4, -0.1);
  in.beta = Eigen::Vector2d(0.5, 0.5);
  in.phi = features(threePoints(), 0.5);
  EXPECT_THROW(certifiedBound(in), std::invalid_argument);
  in.beta = Eigen::Vector3d(0.4, 0.3, 0.3);
  in.alpha = 1.0;
  EXPECT_THROW(certifiedBound(in), std::invalid_argument);
  in.alpha = 0.1;
  in.epsilon = -0.1;
  EXPECT_THROW(certifiedBound(in), std::invalid_argument);
}

}  // namespace
}  // namespace drcmpc
