// The CKME operator and predictor against the closed form computed independently (own Gram
// matrix, Eigen LDLT), derivatives against finite differences, the DR sample weights, and the
// model validation messages. Every dataset comes from the simulated-obstacle fixture.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/predict/ckme_step.h"
#include "core/predict/context.h"
#include "core/predict/fitted_ckme.h"
#include "derivative_check.h"
#include "test_fixtures.h"

namespace drcmpc::test {
namespace {

// Independent closed form: beta(z) = (K_Z + N_s lambda I)^{-1} k(z) with a Gram matrix built
// entry by entry here (no RbfKernel), solved with LDLT (the library uses LLT and an inverse).
Eigen::VectorXd closedFormBeta(const Eigen::MatrixXd& Z, double l, double lambda,
                               const Eigen::VectorXd& z) {
  const Eigen::Index m = Z.rows();
  Eigen::MatrixXd A(m, m);
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < m; ++j)
      A(i, j) = std::exp(-(Z.row(i) - Z.row(j)).squaredNorm() / (2.0 * l * l));
  A.diagonal().array() += static_cast<double>(m) * lambda;
  Eigen::VectorXd k(m);
  for (Eigen::Index j = 0; j < m; ++j)
    k[j] = std::exp(-(z - Z.row(j).transpose()).squaredNorm() / (2.0 * l * l));
  return A.ldlt().solve(k);
}

Eigen::Vector2d closedFormMean(const CkmeStepData& d, double lambda, const Eigen::VectorXd& z) {
  return d.P.transpose() * closedFormBeta(d.Z, d.input_length_scale, lambda, z);
}

// A plausible ego plan at 10 m/s in its lane with a little lateral motion: p(1..n) stacked.
Eigen::VectorXd egoPlan(int n, double wiggle = 0.05) {
  Eigen::VectorXd plan(2 * n);
  for (int k = 1; k <= n; ++k) {
    plan[2 * (k - 1)] = 1.0 * k + wiggle * std::sin(1.3 * k);
    plan[2 * (k - 1) + 1] = 0.5 + wiggle * k;
  }
  return plan;
}

// [p(0), p(1), ..., p(i-1)] as columns.
Eigen::Matrix2Xd egoColumns(const State& ego0, const Eigen::VectorXd& plan, int i) {
  Eigen::Matrix2Xd xy(2, i);
  xy.col(0) = ego0.head<2>();
  for (int k = 1; k < i; ++k) xy.col(k) = plan.segment<2>(2 * (k - 1));
  return xy;
}

TEST(CkmeStep, FiveRowsMatchTheClosedForm) {
  const CkmeModel full = makeFixtureModel(FixtureOptions{});
  for (int s : {0, 3, 7}) {
    CkmeStepData d = full.steps[static_cast<size_t>(s)];
    ASSERT_GE(d.Z.rows(), 6);
    const Eigen::MatrixXd Zall = d.Z;
    d.Z = Zall.topRows(5).eval();
    d.P = d.P.topRows(5).eval();
    const CkmeStep st(d, full.lambda);
    ASSERT_EQ(st.samples(), 5);
    ASSERT_EQ(st.contextDim(), 2 * (s + 2));
    // Queries: a row of the dataset itself, a held-out fixture context (row 6), and a point
    // between two rows.
    const Eigen::VectorXd queries[] = {Zall.row(1).transpose(), Zall.row(5).transpose(),
                                       0.5 * (Zall.row(0) + Zall.row(2)).transpose()};
    for (const Eigen::VectorXd& z : queries) {
      const Eigen::VectorXd ref = closedFormBeta(d.Z, d.input_length_scale, full.lambda, z);
      const Eigen::VectorXd b = st.beta(z);
      ASSERT_EQ(b.size(), 5);
      EXPECT_LT((b - ref).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + ref.cwiseAbs().maxCoeff()))
          << "step " << s + 1 << ": beta " << b.transpose() << " vs " << ref.transpose();
      const Eigen::Vector2d y = d.P.transpose() * ref;  // meanOutput = P^T beta
      EXPECT_LT((st.meanOutput(z) - y).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + y.norm()));
      // W^T k(z) and A^{-1} k(z) are the same maps.
      Eigen::VectorXd k;
      st.kernelVector(z, k);
      EXPECT_LT((st.weightMap() * k - ref).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + ref.norm()));
    }
    // At a training context with lambda small the operator nearly interpolates: beta ~ e_1.
    const Eigen::VectorXd b1 = st.beta(d.Z.row(1).transpose());
    EXPECT_GT(b1[1], 0.9) << "step " << s + 1;
  }
}

TEST(CkmeStep, RejectsANonPositiveDefiniteSystem) {
  CkmeStepData d = makeFixtureModel(FixtureOptions{}).steps[0];
  // A negative regulariser large enough to make K_Z + N_s lambda I indefinite:
  // the Gram matrix has eigenvalues <= N_s = 8, so N_s * lambda = -8 * 2 = -16 breaks it.
  EXPECT_THROW(CkmeStep(d, -2.0), std::invalid_argument);
}

class CkmePredictorForms : public ::testing::TestWithParam<CkmeOutput> {};

TEST_P(CkmePredictorForms, MeanMatchesContextPlusClosedForm) {
  const CkmeOutput out = GetParam();
  for (CkmeFrame frame : {CkmeFrame::EgoRelativeX, CkmeFrame::Absolute}) {
    const auto ckme = fixtureCkme(8, out, frame);
    const ContextSpec spec = ckme->spec();
    CkmePredictor pred(ckme);
    const State ego0(3.0, 0.5, 0.0, 10.0), obs0(12.0, 0.6, 0.02, 1.2);
    pred.prepare(ego0, obs0);
    for (int i = 1; i <= ckme->horizon(); ++i) {
      ASSERT_EQ(pred.dependence(i), i - 1);
      Eigen::VectorXd plan = egoPlan(i - 1);
      for (Eigen::Index k = 0; k < plan.size(); k += 2) plan[k] += ego0[kPx];
      Eigen::VectorXd z(spec.contextDim(i));
      buildContext(spec, i, egoColumns(ego0, plan, i), obs0, z);
      // The predictor's own context must be the one buildContext forms.
      Eigen::VectorXd zp;
      pred.context(i, plan, zp);
      ASSERT_EQ(zp.size(), z.size());
      EXPECT_LT((zp - z).cwiseAbs().maxCoeff(), 1e-12) << "step " << i;
      const Eigen::Vector2d base = predictionBase(spec, i, ego0[kPx], obs0);
      EXPECT_LT((pred.base(i) - base).norm(), 1e-12);
      const Eigen::Vector2d expect =
          base +
          closedFormMean(ckme->model().steps[static_cast<size_t>(i - 1)], ckme->model().lambda, z);
      const Eigen::Vector2d got = pred.mean(i, plan, nullptr);
      EXPECT_LT((got - expect).norm(), 1e-9 * (1.0 + expect.norm()))
          << toString(out) << " " << toString(frame) << " step " << i << ": " << got.transpose()
          << " vs " << expect.transpose();
    }
  }
}

TEST_P(CkmePredictorForms, FarFromTheDataTendsToTheBase) {
  const CkmeOutput out = GetParam();
  const auto ckme = fixtureCkme(8, out);
  CkmePredictor pred(ckme);
  const State ego0(0.0, 0.5, 0.0, 10.0), obs0(500.0, 0.5, 0.0, 1.0);  // obstacle 500 m ahead
  pred.prepare(ego0, obs0);
  for (int i = 1; i <= ckme->horizon(); ++i) {
    const Eigen::Vector2d m = pred.mean(i, egoPlan(i - 1), nullptr);
    if (out == CkmeOutput::ResidualCv) {
      // Constant velocity: (500 + i * 0.1 * 1 * cos 0, 0.5 + 0) = (500 + 0.1 i, 0.5)
      const Eigen::Vector2d cv(500.0 + 0.1 * i, 0.5);
      EXPECT_LT((m - cv).norm(), 1e-9) << "step " << i << ": " << m.transpose();
    } else {
      // Position form: every kernel weight vanishes, so the prediction is the frame origin
      // o = (px_ego(0), 0) = (0, 0), not anywhere near the obstacle.
      EXPECT_LT(m.norm(), 1e-9) << "step " << i << ": " << m.transpose();
    }
  }
}

TEST_P(CkmePredictorForms, MeanJacobianMatchesCentralDifferences) {
  const auto ckme = fixtureCkme(8, GetParam());
  CkmePredictor pred(ckme);
  // Obstacle close to the ego's path so that the kernel weights are far from zero.
  pred.prepare(State(0.0, 0.5, 0.0, 10.0), State(6.0, 0.7, 0.05, 1.0));
  const double h = 1e-6;
  double largest = 0.0;
  for (int i = 2; i <= ckme->horizon(); ++i) {
    const Eigen::VectorXd plan = egoPlan(i - 1);
    Eigen::MatrixXd dq;
    pred.mean(i, plan, &dq);
    ASSERT_EQ(dq.rows(), 2);
    ASSERT_EQ(dq.cols(), 2 * (i - 1));
    Eigen::MatrixXd fd(2, 2 * (i - 1));
    for (int c = 0; c < 2 * (i - 1); ++c) {
      Eigen::VectorXd pp = plan, pm = plan;
      pp[c] += h;
      pm[c] -= h;
      fd.col(c) = (pred.mean(i, pp, nullptr) - pred.mean(i, pm, nullptr)) / (2 * h);
    }
    largest = std::max(largest, dq.cwiseAbs().maxCoeff());
    expectClose(
        dq, fd, 1e-7,
        std::string("mean Jacobian ") + toString(GetParam()) + " step " + std::to_string(i));
  }
  EXPECT_GT(largest, 1e-3) << "the prediction should depend on the plan somewhere";
}

TEST_P(CkmePredictorForms, MeanHessianMatchesSecondDifferences) {
  const auto ckme = fixtureCkme(8, GetParam());
  CkmePredictor pred(ckme);
  pred.prepare(State(0.0, 0.5, 0.0, 10.0), State(6.0, 0.7, 0.05, 1.0));
  const double h = 1e-4;
  const Eigen::Vector2d w(0.7, -1.3);
  for (int i = 2; i <= ckme->horizon(); ++i) {
    const Eigen::VectorXd plan = egoPlan(i - 1);
    const int n = 2 * (i - 1);
    auto f = [&](const Eigen::VectorXd& q) { return w.dot(pred.mean(i, q, nullptr)); };
    Eigen::MatrixXd fd(n, n);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        Eigen::VectorXd pp = plan, pm = plan, mp = plan, mm = plan;
        pp[a] += h, pp[b] += h;
        pm[a] += h, pm[b] -= h;
        mp[a] -= h, mp[b] += h;
        mm[a] -= h, mm[b] -= h;
        fd(a, b) = (f(pp) - f(pm) - f(mp) + f(mm)) / (4 * h * h);
      }
    Eigen::MatrixXd H;
    pred.meanHessian(i, plan, w, H);
    expectClose(H, fd, 2e-5,
                std::string("mean Hessian ") + toString(GetParam()) + " step " + std::to_string(i));
  }
}

INSTANTIATE_TEST_SUITE_P(Outputs, CkmePredictorForms,
                         ::testing::Values(CkmeOutput::ResidualCv, CkmeOutput::Position),
                         [](const auto& info) {
                           return info.param == CkmeOutput::ResidualCv ? "residual_cv" : "position";
                         });

TEST(FittedCkme, SampleWeightsSumToOneInResidualForm) {
  const auto ckme = fixtureCkme();
  ASSERT_TRUE(ckme->hasVirtualSample());
  CkmePredictor pred(ckme);
  pred.prepare(State(0.0, 0.5, 0.0, 10.0), State(10.0, 0.5, 0.0, 1.0));
  for (int i = 1; i <= ckme->horizon(); ++i) {
    Eigen::VectorXd z;
    pred.context(i, egoPlan(i - 1), z);
    const Eigen::VectorXd beta = ckme->step(i).beta(z);
    const Eigen::VectorXd w = ckme->sampleWeights(beta);
    ASSERT_EQ(w.size(), beta.size() + 1);
    ASSERT_EQ(ckme->dr(i).Y.rows(), w.size());
    EXPECT_NEAR(w.sum(), 1.0, 1e-12) << "step " << i;
    EXPECT_EQ(w.head(beta.size()), beta);
    EXPECT_NEAR(w[beta.size()], 1.0 - beta.sum(), 1e-15);
    // The virtual sample sits at residual 0 (the constant-velocity position).
    EXPECT_EQ(ckme->dr(i).Y.bottomRows(1).norm(), 0.0);
    // The completed embedding's mean is CMPC's mean: sum_j w_j Y_j = P^T beta.
    const Eigen::Vector2d mean = ckme->dr(i).Y.transpose() * w;
    EXPECT_LT((mean - ckme->step(i).outputs().transpose() * beta).norm(), 1e-12);
  }
}

TEST(FittedCkme, PositionFormAddsNoSample) {
  const auto ckme = fixtureCkme(8, CkmeOutput::Position);
  EXPECT_FALSE(ckme->hasVirtualSample());
  const Eigen::VectorXd beta = ckme->step(2).beta(ckme->step(2).contexts().row(0).transpose());
  EXPECT_EQ(ckme->sampleWeights(beta), beta);
  EXPECT_EQ(ckme->dr(2).Y.rows(), ckme->step(2).samples());
}

std::string validationMessage(const CkmeModel& m) {
  try {
    m.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(CkmeModelValidate, FixtureModelIsValid) {
  EXPECT_EQ(validationMessage(makeFixtureModel(FixtureOptions{})), "");
}

TEST(CkmeModelValidate, WrongContextWidthNamesTheStep) {
  CkmeModel m = makeFixtureModel(FixtureOptions{});
  Eigen::MatrixXd& Z = m.steps[0].Z;
  Z.conservativeResize(Eigen::NoChange, Z.cols() + 1);  // dim z_1 = 4; now 5
  Z.col(Z.cols() - 1).setZero();
  const std::string msg = validationMessage(m);
  EXPECT_NE(msg.find("steps[0].Z"), std::string::npos) << msg;
  EXPECT_NE(msg.find("expected 4"), std::string::npos) << msg;
  EXPECT_THROW(FittedCkme{m}, std::invalid_argument);
}

TEST(CkmeModelValidate, NaNIsNotAFiniteNumber) {
  CkmeModel m = makeFixtureModel(FixtureOptions{});
  m.steps[1].P(2, 1) = std::numeric_limits<double>::quiet_NaN();
  const std::string msg = validationMessage(m);
  EXPECT_NE(msg.find("steps[1].P"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a finite"), std::string::npos) << msg;
  EXPECT_NE(msg.find("row 2 column 1"), std::string::npos) << msg;

  CkmeModel m2 = makeFixtureModel(FixtureOptions{});
  m2.steps[4].Z(0, 3) = std::numeric_limits<double>::infinity();
  const std::string msg2 = validationMessage(m2);
  EXPECT_NE(msg2.find("steps[4].Z"), std::string::npos) << msg2;
  EXPECT_NE(msg2.find("not a finite"), std::string::npos) << msg2;
}

TEST(CkmeModelValidate, NegativeLengthScales) {
  CkmeModel m = makeFixtureModel(FixtureOptions{});
  m.steps[2].input_length_scale = -1.0;
  std::string msg = validationMessage(m);
  EXPECT_NE(msg.find("steps[2].input_length_scale"), std::string::npos) << msg;
  m = makeFixtureModel(FixtureOptions{});
  m.steps[5].output_length_scale = 0.0;
  msg = validationMessage(m);
  EXPECT_NE(msg.find("steps[5].output_length_scale"), std::string::npos) << msg;
  m = makeFixtureModel(FixtureOptions{});
  m.steps[6].epsilon = -0.1;
  msg = validationMessage(m);
  EXPECT_NE(msg.find("steps[6].epsilon"), std::string::npos) << msg;
}

TEST(CkmeModelValidate, StepCountAndIndex) {
  CkmeModel m = makeFixtureModel(FixtureOptions{});
  m.steps.pop_back();
  std::string msg = validationMessage(m);
  EXPECT_EQ(msg.rfind("steps:", 0), 0u) << msg;
  m = makeFixtureModel(FixtureOptions{});
  m.steps[3].i = 5;
  msg = validationMessage(m);
  EXPECT_NE(msg.find("steps[3].i"), std::string::npos) << msg;
  m = makeFixtureModel(FixtureOptions{});
  m.steps[3].P = m.steps[3].P.topRows(3).eval();
  msg = validationMessage(m);
  EXPECT_NE(msg.find("steps[3].P"), std::string::npos) << msg;
}

}  // namespace
}  // namespace drcmpc::test
