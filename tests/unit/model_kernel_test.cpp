// The kinematic bicycle and the RBF kernel: values against hand arithmetic, exact first and
// second derivatives against central finite differences, and the median heuristic on hand
// examples.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/model/bicycle.h"
#include "core/predict/rbf_kernel.h"
#include "derivative_check.h"
#include "test_fixtures.h"

namespace drcmpc::test {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

State stepAt(const BicycleModel& m, const Vec6& y) { return m.step(y.head<4>(), y.tail<2>()); }

// Random (x, u) inside the planner's boxes (theta over a full turn so every trig branch shows).
Vec6 randomPoint(std::mt19937& rng) {
  std::uniform_real_distribution<double> px(-20.0, 20.0), py(0.0, 2.0), th(0.0, 6.2), v(0.0, 15.0),
      a(-4.0, 4.0), d(-0.5, 0.5);
  Vec6 y;
  y << px(rng), py(rng), th(rng), v(rng), a(rng), d(rng);
  return y;
}

TEST(BicycleModel, StepStraightAccelerating) {
  const BicycleModel m;  // L = 2.5 m, Ts = 0.1 s
  const State n = m.step(State(1.0, 0.5, 0.0, 10.0), Control(2.0, 0.0));
  // px+ = 1 + 0.1 * 10 * cos 0 = 2;  py+ = 0.5 + 0.1 * 10 * sin 0 = 0.5
  // th+ = 0 + 0.1 * 10 * tan 0 / 2.5 = 0;  v+ = 10 + 0.1 * 2 = 10.2
  EXPECT_DOUBLE_EQ(n[kPx], 2.0);
  EXPECT_DOUBLE_EQ(n[kPy], 0.5);
  EXPECT_DOUBLE_EQ(n[kTheta], 0.0);
  EXPECT_DOUBLE_EQ(n[kV], 10.2);
}

TEST(BicycleModel, StepTurningBraking) {
  const BicycleModel m;
  const double th = M_PI / 6.0, delta = std::atan(0.25);
  const State n = m.step(State(1.0, 0.5, th, 10.0), Control(-3.0, delta));
  // px+ = 1 + 0.1 * 10 * cos(pi/6) = 1 + sqrt(3)/2 = 1.8660254037844386
  // py+ = 0.5 + 0.1 * 10 * sin(pi/6) = 0.5 + 0.5 = 1.0
  // th+ = pi/6 + 0.1 * 10 * 0.25 / 2.5 = pi/6 + 0.1
  // v+  = 10 + 0.1 * (-3) = 9.7
  EXPECT_NEAR(n[kPx], 1.8660254037844386, 1e-14);
  EXPECT_NEAR(n[kPy], 1.0, 1e-14);
  EXPECT_NEAR(n[kTheta], M_PI / 6.0 + 0.1, 1e-14);
  EXPECT_NEAR(n[kV], 9.7, 1e-14);
}

TEST(BicycleModel, StepUsesConfiguredWheelbaseAndDt) {
  BicycleModel m;
  m.wheelbase = 4.0;
  m.dt = 0.2;
  const State n = m.step(State(0.0, 0.0, M_PI / 2.0, 5.0), Control(1.0, M_PI / 4.0));
  // px+ = 0 + 0.2 * 5 * cos(pi/2) = 0;  py+ = 0 + 0.2 * 5 * 1 = 1
  // th+ = pi/2 + 0.2 * 5 * tan(pi/4) / 4 = pi/2 + 0.25;  v+ = 5 + 0.2 * 1 = 5.2
  EXPECT_NEAR(n[kPx], 0.0, 1e-15);
  EXPECT_NEAR(n[kPy], 1.0, 1e-15);
  EXPECT_NEAR(n[kTheta], M_PI / 2.0 + 0.25, 1e-15);
  EXPECT_NEAR(n[kV], 5.2, 1e-15);
}

TEST(BicycleModel, JacobianMatchesCentralDifferences) {
  const BicycleModel m;
  std::mt19937 rng(11);
  const double h = 1e-6;
  for (int trial = 0; trial < 8; ++trial) {
    const Vec6 y = randomPoint(rng);
    Eigen::Matrix<double, 4, 6> fd;
    for (int j = 0; j < 6; ++j) {
      Vec6 yp = y, ym = y;
      yp[j] += h;
      ym[j] -= h;
      fd.col(j) = (stepAt(m, yp) - stepAt(m, ym)) / (2.0 * h);
    }
    expectClose(m.jacobian(y.head<4>(), y.tail<2>()), fd, 1e-7,
                "bicycle Jacobian, trial " + std::to_string(trial));
  }
}

TEST(BicycleModel, WeightedHessianMatchesSecondDifferences) {
  const BicycleModel m;
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> wdist(-2.0, 2.0);
  const double h = 1e-4;
  for (int trial = 0; trial < 8; ++trial) {
    const Vec6 y = randomPoint(rng);
    const Eigen::Vector4d w(wdist(rng), wdist(rng), wdist(rng), wdist(rng));
    // Independent of the exact Jacobian: second central differences of the scalar w^T f(y).
    auto f = [&](const Vec6& q) { return w.dot(stepAt(m, q)); };
    Eigen::Matrix<double, 6, 6> fd;
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < 6; ++b) {
        Vec6 pp = y, pm = y, mp = y, mm = y;
        pp[a] += h, pp[b] += h;
        pm[a] += h, pm[b] -= h;
        mp[a] -= h, mp[b] += h;
        mm[a] -= h, mm[b] -= h;
        fd(a, b) = (f(pp) - f(pm) - f(mp) + f(mm)) / (4.0 * h * h);
      }
    const Eigen::Matrix<double, 6, 6> H = m.weightedHessian(y.head<4>(), y.tail<2>(), w);
    expectClose(H, fd, 1e-5, "bicycle weighted Hessian, trial " + std::to_string(trial));
    EXPECT_EQ((H - H.transpose()).cwiseAbs().maxCoeff(), 0.0) << "Hessian must be symmetric";
  }
}

TEST(BicycleModel, WeightedHessianIsLinearInWeights) {
  // A zero weight on theta+ leaves no delta curvature; the delta-delta entry is
  // w_theta * Ts * v * 2 sec^2(delta) tan(delta) / L.
  const BicycleModel m;
  const State x(0.0, 0.5, 0.3, 10.0);
  const Control u(1.0, 0.2);
  EXPECT_EQ(m.weightedHessian(x, u, Eigen::Vector4d(1, 1, 0, 1))(5, 5), 0.0);
  const double t = std::tan(0.2), sec2 = 1.0 + t * t;
  // = 1 * 0.1 * 10 * 2 * sec2 * t / 2.5 = 0.8 * sec2 * t
  EXPECT_NEAR(m.weightedHessian(x, u, Eigen::Vector4d(0, 0, 1, 0))(5, 5), 0.8 * sec2 * t, 1e-14);
}

// The kernel is exercised on a real CKME dataset: step 3 of the simulated-obstacle fixture.
struct KernelData {
  Eigen::MatrixXd Z;
  RbfKernel kernel;
};

KernelData fixtureKernelData(int step) {
  const auto ckme = fixtureCkme();
  return {ckme->step(step).contexts(), ckme->step(step).inputKernel()};
}

TEST(RbfKernel, ValueByHand) {
  const RbfKernel k(1.0);
  // ||(0,0) - (1,1)||^2 = 2  ->  exp(-2 / (2 * 1)) = e^-1
  EXPECT_NEAR(k(Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 1)), std::exp(-1.0), 1e-15);
  const RbfKernel k2(2.0);
  // ||(3,0) - (0,0)||^2 = 9, 2 l^2 = 8  ->  exp(-9/8)
  EXPECT_NEAR(k2(Eigen::Vector2d(3, 0), Eigen::Vector2d(0, 0)), std::exp(-9.0 / 8.0), 1e-15);
  EXPECT_EQ(k2(Eigen::Vector2d(3, 0), Eigen::Vector2d(3, 0)), 1.0);
}

TEST(RbfKernel, GramAndVectorAgreeWithPairwiseValues) {
  const KernelData d = fixtureKernelData(3);
  ASSERT_EQ(d.Z.cols(), 8);  // dim z_3 = 2 (3 + 1)
  const Eigen::MatrixXd K = d.kernel.gram(d.Z);
  for (Eigen::Index i = 0; i < d.Z.rows(); ++i)
    for (Eigen::Index j = 0; j < d.Z.rows(); ++j)
      EXPECT_NEAR(K(i, j), d.kernel(d.Z.row(i), d.Z.row(j)), 1e-15);
  const Eigen::VectorXd z = d.Z.row(2).transpose() + Eigen::VectorXd::Constant(8, 0.1);
  Eigen::VectorXd k;
  d.kernel.vector(d.Z, z, k);
  ASSERT_EQ(k.size(), d.Z.rows());
  const double l = d.kernel.lengthScale();
  for (Eigen::Index j = 0; j < d.Z.rows(); ++j)
    EXPECT_NEAR(k[j], std::exp(-(z - d.Z.row(j).transpose()).squaredNorm() / (2 * l * l)), 1e-15);
}

TEST(RbfKernel, JacobianMatchesCentralDifferences) {
  const KernelData d = fixtureKernelData(3);
  const double h = 1e-6;
  std::mt19937 rng(21);
  std::normal_distribution<double> n(0.0, 0.3 * d.kernel.lengthScale());
  for (int row = 0; row < 3; ++row) {
    Eigen::VectorXd z = d.Z.row(row).transpose();
    for (Eigen::Index c = 0; c < z.size(); ++c) z[c] += n(rng);
    Eigen::VectorXd k, kp, km;
    d.kernel.vector(d.Z, z, k);
    Eigen::MatrixXd G;
    d.kernel.jacobian(d.Z, z, k, G);
    Eigen::MatrixXd fd(d.Z.rows(), d.Z.cols());
    for (Eigen::Index c = 0; c < z.size(); ++c) {
      Eigen::VectorXd zp = z, zm = z;
      zp[c] += h;
      zm[c] -= h;
      d.kernel.vector(d.Z, zp, kp);
      d.kernel.vector(d.Z, zm, km);
      fd.col(c) = (kp - km) / (2 * h);
    }
    EXPECT_GT(G.cwiseAbs().maxCoeff(), 1e-3) << "query too far from the data to test anything";
    expectClose(G, fd, 1e-8, "kernel Jacobian near row " + std::to_string(row));
  }
}

TEST(RbfKernel, WeightedHessianMatchesSecondDifferences) {
  const KernelData d = fixtureKernelData(3);
  const double h = 1e-4;
  std::mt19937 rng(22);
  std::normal_distribution<double> n(0.0, 0.3 * d.kernel.lengthScale());
  std::uniform_real_distribution<double> cw(-1.0, 1.0);
  for (int row = 0; row < 3; ++row) {
    Eigen::VectorXd z = d.Z.row(row).transpose();
    for (Eigen::Index c = 0; c < z.size(); ++c) z[c] += n(rng);
    Eigen::VectorXd c(d.Z.rows());
    for (Eigen::Index j = 0; j < c.size(); ++j) c[j] = cw(rng);
    auto f = [&](const Eigen::VectorXd& q) {
      Eigen::VectorXd k;
      d.kernel.vector(d.Z, q, k);
      return c.dot(k);
    };
    const Eigen::Index dim = z.size();
    Eigen::MatrixXd fd(dim, dim);
    for (Eigen::Index a = 0; a < dim; ++a)
      for (Eigen::Index b = 0; b < dim; ++b) {
        Eigen::VectorXd pp = z, pm = z, mp = z, mm = z;
        pp[a] += h, pp[b] += h;
        pm[a] += h, pm[b] -= h;
        mp[a] -= h, mp[b] += h;
        mm[a] -= h, mm[b] -= h;
        fd(a, b) = (f(pp) - f(pm) - f(mp) + f(mm)) / (4 * h * h);
      }
    Eigen::VectorXd k;
    d.kernel.vector(d.Z, z, k);
    Eigen::MatrixXd H;
    d.kernel.weightedHessian(d.Z, z, k, c, H);
    EXPECT_GT(H.cwiseAbs().maxCoeff(), 1e-3);
    expectClose(H, fd, 1e-5, "kernel weighted Hessian near row " + std::to_string(row));
  }
}

TEST(RbfKernel, WeightedHessianByHandInOneDimension) {
  // One sample Z = [0], z = [1], l = 1, c = 2:
  //   k = exp(-1/2);  d2k/dz2 = k ((z - Z)^2 / l^4 - 1 / l^2) = k (1 - 1) = 0
  // and at z = [2]: k = exp(-2), d2k/dz2 = k (4 - 1) = 3 exp(-2), times c = 6 exp(-2).
  const RbfKernel ker(1.0);
  const Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(1, 1);
  const Eigen::VectorXd c = Eigen::VectorXd::Constant(1, 2.0);
  Eigen::VectorXd k;
  Eigen::MatrixXd H;
  Eigen::VectorXd z = Eigen::VectorXd::Constant(1, 1.0);
  ker.vector(Z, z, k);
  ker.weightedHessian(Z, z, k, c, H);
  EXPECT_NEAR(H(0, 0), 0.0, 1e-15);
  z[0] = 2.0;
  ker.vector(Z, z, k);
  ker.weightedHessian(Z, z, k, c, H);
  EXPECT_NEAR(H(0, 0), 6.0 * std::exp(-2.0), 1e-15);
}

TEST(MedianHeuristic, ThreePointsOnALine) {
  // x = 0, 1, 3: squared distances 1, 9, 4 -> median 4 -> l = sqrt(0.5 * 4) = sqrt(2)
  Eigen::MatrixXd X(3, 1);
  X << 0, 1, 3;
  EXPECT_NEAR(medianHeuristicLengthScale(X), std::sqrt(2.0), 1e-15);
  // The same points embedded in 2-D (second coordinate 0): the same distances, the same l.
  Eigen::MatrixXd Y(3, 2);
  Y << 0, 0, 1, 0, 3, 0;
  EXPECT_NEAR(medianHeuristicLengthScale(Y), std::sqrt(2.0), 1e-15);
}

TEST(MedianHeuristic, EvenPairCountAveragesTheMiddleTwo) {
  // x = 0, 1, 3, 7: squared distances 1, 9, 49, 4, 36, 16 -> sorted 1 4 9 16 36 49
  // median (9 + 16) / 2 = 12.5 -> l = sqrt(0.5 * 12.5) = sqrt(6.25) = 2.5
  Eigen::MatrixXd X(4, 1);
  X << 0, 1, 3, 7;
  EXPECT_NEAR(medianHeuristicLengthScale(X), 2.5, 1e-15);
}

TEST(MedianHeuristic, DegenerateInputsGiveOne) {
  EXPECT_EQ(medianHeuristicLengthScale(Eigen::MatrixXd::Zero(1, 3)), 1.0);
  EXPECT_EQ(medianHeuristicLengthScale(Eigen::MatrixXd::Zero(0, 3)), 1.0);
  EXPECT_EQ(medianHeuristicLengthScale(Eigen::MatrixXd::Constant(5, 2, 4.0)), 1.0);
}

}  // namespace
}  // namespace drcmpc::test
