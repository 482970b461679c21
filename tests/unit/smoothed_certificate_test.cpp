// The smoothed certified bound (condensed DRCMPC's row) against the exact bound of
// core/risk/certified_bound.h (the lifted form's optimum: the same problem solved exactly), and
// its first and second derivatives against finite differences.
#include "core/risk/smoothed_certificate.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <stdexcept>

#include "certificate_instances.h"
#include "core/risk/certified_bound.h"
#include "derivative_check.h"

namespace drcmpc {
namespace {

using namespace test;

Eigen::VectorXd weights(const CertifiedBoundInput& in) { return in.phi.transpose() * in.beta; }

// A cold solve of one instance, so that finite differences share no warm start.
double smoothedValue(const CertifiedBoundInput& in, double gap, const Eigen::VectorXd& c,
                     const Eigen::VectorXd& b) {
  SmoothedCertificate s;
  s.setFeatures(in.phi);
  s.setParameters(in.epsilon, in.alpha, gap);
  EXPECT_TRUE(s.solve(c, b));
  return s.value();
}

// The planner's instances, and the same ones moved so that several samples are unsafe (c > 0):
// the bound then sits near 0 and the rows near activity, where smoothing matters most.
std::vector<CertifiedBoundInput> instances() {
  std::vector<CertifiedBoundInput> out = plannerInstances();
  const size_t n = out.size();
  for (size_t k = 0; k < n; ++k) {
    CertifiedBoundInput near = out[k];
    near.c.array() += 0.2 - near.c.maxCoeff();
    out.push_back(near);
  }
  return out;
}

TEST(SmoothedCertificate, IsAnUpperBoundWithinTheStatedGap) {
  for (const CertifiedBoundInput& in : instances()) {
    const CertifiedBoundResult exact = certifiedBound(in);
    ASSERT_TRUE(exact.bounded && exact.converged);
    for (double gap : {1e-2, 1e-3, 1e-4}) {
      SmoothedCertificate s;
      s.setFeatures(in.phi);
      s.setParameters(in.epsilon, in.alpha, gap);
      EXPECT_DOUBLE_EQ(s.mu(), gap / (2.0 * static_cast<double>(in.c.size()) + 2.0));
      ASSERT_TRUE(s.solve(in.c, weights(in)));
      // B <= G <= B + nu mu = B + gap (exact's own accuracy is 1e-10).
      EXPECT_GE(s.value(), exact.bound - 1e-9) << "gap " << gap;
      EXPECT_LE(s.value(), exact.bound + gap + 1e-9) << "gap " << gap;
      // The certificate behind it is feasible, and its objective (with ||w|| for u) is <= G.
      const Eigen::VectorXd w = s.w();
      const Eigen::VectorXd f = (in.phi * w).array() + s.g0();
      EXPECT_GT((f - in.c).minCoeff() - s.t(), 0.0);
      EXPECT_GT(f.minCoeff(), 0.0);
      const double objective =
          -s.t() + (s.g0() + weights(in).dot(w) + in.epsilon * w.norm()) / in.alpha;
      EXPECT_LE(objective, s.value() + 1e-12);
    }
  }
}

TEST(SmoothedCertificate, ApproachesTheExactSensitivityAsTheGapShrinks) {
  // Where B is differentiable its gradient in c is the exact solver's multipliers; G's gradient
  // (a probability vector too: sum 1, >= 0) approaches it.
  for (const CertifiedBoundInput& in : plannerInstances()) {
    const CertifiedBoundResult exact = certifiedBound(in);
    SmoothedCertificate s;
    s.setFeatures(in.phi);
    s.setParameters(in.epsilon, in.alpha, 1e-7);
    ASSERT_TRUE(s.solve(in.c, weights(in)));
    EXPECT_NEAR(s.gradientC().sum(), 1.0, 1e-8);
    EXPECT_GE(s.gradientC().minCoeff(), -1e-12);
    EXPECT_LT((s.gradientC() - exact.dbound_dc).lpNorm<Eigen::Infinity>(), 2e-2);
  }
}

TEST(SmoothedCertificate, FirstDerivativesMatchFiniteDifferences) {
  const double h = 1e-6;
  for (const CertifiedBoundInput& in : instances()) {
    for (double gap : {1e-2, 1e-3}) {
      SmoothedCertificate s;
      s.setFeatures(in.phi);
      s.setParameters(in.epsilon, in.alpha, gap);
      const Eigen::VectorXd b = weights(in);
      ASSERT_TRUE(s.solve(in.c, b));
      Eigen::VectorXd fd_c(in.c.size()), fd_b(b.size());
      for (Eigen::Index j = 0; j < in.c.size(); ++j) {
        Eigen::VectorXd up = in.c, down = in.c;
        up(j) += h;
        down(j) -= h;
        fd_c(j) = (smoothedValue(in, gap, up, b) - smoothedValue(in, gap, down, b)) / (2 * h);
      }
      for (Eigen::Index q = 0; q < b.size(); ++q) {
        Eigen::VectorXd up = b, down = b;
        up(q) += h;
        down(q) -= h;
        fd_b(q) = (smoothedValue(in, gap, in.c, up) - smoothedValue(in, gap, in.c, down)) / (2 * h);
      }
      expectClose(s.gradientC(), fd_c, 1e-5, "dG/dc");
      expectClose(s.gradientB(), fd_b, 1e-5, "dG/db");
    }
  }
}

TEST(SmoothedCertificate, HessianMatchesFiniteDifferencesOfTheGradient) {
  // theta = x: Cx = [I 0], Bx = [0 I], so chain() returns the full Hessian in (c, b).
  const double h = 1e-7;
  for (const CertifiedBoundInput& in : instances()) {
    for (double gap : {1e-2, 1e-3}) {
      const Eigen::Index m = in.c.size(), r = in.phi.cols();
      const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(m + r, m + r);
      const Eigen::MatrixXd Cx = I.topRows(m), Bx = I.bottomRows(r);
      auto gradient = [&](const Eigen::VectorXd& theta) {
        SmoothedCertificate s;
        s.setFeatures(in.phi);
        s.setParameters(in.epsilon, in.alpha, gap);
        EXPECT_TRUE(s.solve(theta.head(m), theta.tail(r)));
        Eigen::VectorXd g(m + r);
        g << s.gradientC(), s.gradientB();
        return g;
      };
      Eigen::VectorXd theta(m + r);
      theta << in.c, weights(in);
      SmoothedCertificate s;
      s.setFeatures(in.phi);
      s.setParameters(in.epsilon, in.alpha, gap);
      ASSERT_TRUE(s.solve(in.c, weights(in)));
      Eigen::VectorXd grad;
      Eigen::MatrixXd hess;
      s.chain(Cx, Bx, grad, hess);
      expectClose(grad, gradient(theta), 1e-12, "chain gradient");
      Eigen::MatrixXd fd(m + r, m + r);
      for (Eigen::Index k = 0; k < m + r; ++k) {
        Eigen::VectorXd up = theta, down = theta;
        up(k) += h;
        down(k) -= h;
        fd.col(k) = (gradient(up) - gradient(down)) / (2 * h);
      }
      // Relative to the largest curvature: entries near 1/mu dominate where rows are active.
      const double scale = std::max(1.0, fd.cwiseAbs().maxCoeff());
      expectClose(hess / scale, fd / scale, 1e-5, "d2G/dtheta2");
      EXPECT_LT((hess - hess.transpose()).norm(), 1e-12 * scale);
    }
  }
}

TEST(SmoothedCertificate, WarmSolvesAgreeWithColdOnes) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (const CertifiedBoundInput& in : instances()) {
    SmoothedCertificate warm;
    warm.setFeatures(in.phi);
    warm.setParameters(in.epsilon, in.alpha, 1e-3);
    int warm_steps = 0, cold_steps = 0;
    Eigen::VectorXd c = in.c;
    for (int k = 0; k < 20; ++k) {
      for (Eigen::Index j = 0; j < c.size(); ++j) c(j) += 0.01 * n01(rng);
      ASSERT_TRUE(warm.solve(c, weights(in)));
      warm_steps += warm.newtonSteps();
      SmoothedCertificate cold;
      cold.setFeatures(in.phi);
      cold.setParameters(in.epsilon, in.alpha, 1e-3);
      ASSERT_TRUE(cold.solve(c, weights(in)));
      cold_steps += cold.newtonSteps();
      EXPECT_NEAR(warm.value(), cold.value(), 1e-11 * (1.0 + std::abs(cold.value())));
    }
    // Warm starts are what makes the inner solves cheap inside the planner.
    EXPECT_LT(warm_steps, cold_steps);
  }
}

TEST(SmoothedCertificate, AnEmptyBallHasNoMinimiser) {
  // beta sums to 0.4: no distribution lies within a small ball of it, B = -inf.
  CertifiedBoundInput in;
  Eigen::MatrixXd p(3, 2);
  p << 0.0, 0.0, 0.6, 0.1, 0.2, 0.7;
  in.phi = choleskyFeatures(p, 0.5);
  in.c = Eigen::Vector3d(-3.2, -0.4, 0.3);
  in.beta = Eigen::Vector3d(0.2, 0.1, 0.1);
  in.epsilon = 1e-3;
  in.alpha = 0.1;
  ASSERT_FALSE(certifiedBound(in).bounded);
  SmoothedCertificate s;
  s.setFeatures(in.phi);
  s.setParameters(in.epsilon, in.alpha, 1e-3);
  EXPECT_FALSE(s.solve(in.c, weights(in)));
  EXPECT_TRUE(std::isnan(s.value()));
  // The same instance with a ball that reaches the simplex is bounded again.
  in.epsilon = 2.0;
  s.setParameters(in.epsilon, in.alpha, 1e-3);
  ASSERT_TRUE(certifiedBound(in).bounded);
  EXPECT_TRUE(s.solve(in.c, weights(in)));
}

TEST(SmoothedCertificate, InvalidInputsThrow) {
  SmoothedCertificate s;
  EXPECT_THROW(s.setParameters(0.1, 0.1, 1e-3), std::invalid_argument);  // no features yet
  EXPECT_THROW(s.setFeatures(Eigen::MatrixXd()), std::invalid_argument);
  s.setFeatures(Eigen::MatrixXd::Identity(3, 3));
  EXPECT_THROW(s.setParameters(0.0, 0.1, 1e-3), std::invalid_argument);
  EXPECT_THROW(s.setParameters(0.1, 1.0, 1e-3), std::invalid_argument);
  EXPECT_THROW(s.setParameters(0.1, 0.1, 0.0), std::invalid_argument);
  EXPECT_THROW(s.setParameters(0.1, 0.1, std::numeric_limits<double>::infinity()),
               std::invalid_argument);
  s.setParameters(0.1, 0.1, 1e-3);
  EXPECT_THROW(s.solve(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

}  // namespace
}  // namespace drcmpc
