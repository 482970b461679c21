// The family of independent instances (bench/independent_instances.h) and what DRCMPC must do on
// hostile ones: an obstacle exactly on the ego, or on the ego's first planned position, gives a
// status and finite numbers for each formulation and 1, 2 and 4 obstacles; and the solve
// ladder's lifted rungs (core/planner/solve_ladder.h) take over where condensed rows fail.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "bench/independent_instances.h"
#include "core/planner/planner.h"
#include "core/planner/problem.h"
#include "core/planner/solve_ladder.h"
#include "core/predict/rbf_kernel.h"
#include "core/risk/embedding_features.h"
#include "core/risk/smoothed_certificate.h"
#include "describe_response.h"
#include "io/model_json.h"

namespace drcmpc::test {
namespace {

constexpr std::uint64_t kSeed = 25;

TEST(IndependentInstances, AreReproducibleAndOrdinaryModelFiles) {
  const IndependentInstance a = makeIndependentInstance(kSeed, 7);
  const IndependentInstance b = makeIndependentInstance(kSeed, 7);
  const IndependentInstance c = makeIndependentInstance(kSeed, 8);
  EXPECT_EQ(toJson(a.model).dump(), toJson(b.model).dump());
  EXPECT_NE(toJson(a.model).dump(), toJson(c.model).dump());
  // What the model reader accepts, unchanged by the round trip.
  EXPECT_EQ(toJson(modelFromJson(toJson(a.model))).dump(), toJson(a.model).dump());
  EXPECT_EQ(a.model.steps.front().Z.rows(), a.samples);
  EXPECT_EQ(static_cast<int>(a.request.obstacles.size()), a.obstacles);
}

TEST(IndependentInstances, DrawEveryParameterRange) {
  bool samples[65] = {}, obstacles[5] = {};
  double eps_lo = 1, eps_hi = 0, scale_lo = 1, scale_hi = 1;
  for (int id = 0; id < 100; ++id) {
    const IndependentInstance inst = makeIndependentInstance(kSeed, id);
    samples[inst.samples] = true;
    obstacles[inst.obstacles] = true;
    eps_lo = std::min(eps_lo, inst.epsilon);
    eps_hi = std::max(eps_hi, inst.epsilon);
    scale_lo = std::min({scale_lo, inst.input_scale_factor, inst.output_scale_factor});
    scale_hi = std::max({scale_hi, inst.input_scale_factor, inst.output_scale_factor});
  }
  for (int n : {8, 16, 32, 64}) EXPECT_TRUE(samples[n]) << n;
  for (int n = 1; n <= 4; ++n) EXPECT_TRUE(obstacles[n]) << n;
  EXPECT_LT(eps_lo, 0.03);
  EXPECT_GT(eps_hi, 0.5);
  EXPECT_LT(scale_lo, 0.5);
  EXPECT_GT(scale_hi, 2.0);
}

// A plan that gave a status: every number in it finite (a DR bound may be -inf, a vacuous
// ball, but never NaN).
void expectStatusAndFiniteNumbers(const PlanResponse& r) {
  EXPECT_NE(r.status, PlanStatus::Invalid) << describe(r);
  ASSERT_FALSE(r.states.empty()) << describe(r);
  for (const State& x : r.states) EXPECT_TRUE(x.allFinite()) << describe(r);
  for (const Control& u : r.controls) EXPECT_TRUE(u.allFinite()) << describe(r);
  for (const auto& row : r.risk)
    for (double b : row) EXPECT_FALSE(std::isnan(b)) << describe(r);
  EXPECT_TRUE(std::isfinite(r.cost)) << describe(r);
}

// Obstacles on the ego, or on its first planned position p(1) = p(0) + Ts v (cos th, sin th),
// the others 10 m apart ahead; both formulations on the samples' support and the condensed
// rows on the reachable one (the default), 1, 2 and 4 obstacles.
void planWithObstacleAt(double ahead) {
  const IndependentInstance inst = makeIndependentInstance(kSeed, 0);
  auto model = std::make_shared<const FittedCkme>(inst.model);
  const std::pair<DrFormulation, DrSupport> settings[] = {
      {DrFormulation::Lifted, DrSupport::Samples},
      {DrFormulation::Condensed, DrSupport::Samples},
      {DrFormulation::Condensed, DrSupport::Reachable}};
  for (const auto& [form, support] : settings) {
    PlannerConfig config;
    config.dr_formulation = form;
    config.dr_support = support;
    config.solver.max_cpu_time = 5.0;  // a status either way; the bound keeps the test short
    auto planner = makePlanner(PlannerKind::Drcmpc, config, model);
    for (int n : {1, 2, 4}) {
      SCOPED_TRACE(std::string(toString(form)) + " on " + toString(support) + ", " +
                   std::to_string(n) + " obstacles");
      PlanRequest r = inst.request;
      r.obstacles.clear();
      const State& ego = r.ego;
      for (int o = 0; o < n; ++o)
        r.obstacles.push_back(
            {"o" + std::to_string(o), State(ego[kPx] + ahead + 10.0 * o, ego[kPy], 0.0, 1.0)});
      planner->resetWarmStart();
      expectStatusAndFiniteNumbers(planner->plan(r));
    }
  }
}

TEST(HostileInstances, AnObstacleExactlyOnTheEgo) { planWithObstacleAt(0.0); }

TEST(HostileInstances, AnObstacleOnTheEgosFirstPlannedPosition) {
  const IndependentInstance inst = makeIndependentInstance(kSeed, 0);
  planWithObstacleAt(0.1 * inst.request.ego[kV]);
}

// The lifted rungs: with condensed problems that cannot converge (an iteration limit of 2), the
// ladder brakes without a fallback (after the condensed soft rung) and, with one, plans through
// the lifted form's rungs right after the failed hard solve, logging them as lifted_* attempts.
TEST(LiftedFallback, TakesOverWhereTheCondensedRowsGiveNoPlan) {
  const IndependentInstance inst = makeIndependentInstance(kSeed, 0);
  auto model = std::make_shared<const FittedCkme>(inst.model);
  PlannerConfig starved;
  starved.dr_support = DrSupport::Samples;  // the lifted fallback's support
  starved.solver.max_cpu_time = 60.0;
  starved.solver.max_iterations = 2;
  starved.dr_max_iterations = 2;
  PlannerConfig lifted_config;
  lifted_config.solver.max_cpu_time = 60.0;
  lifted_config.dr_formulation = DrFormulation::Lifted;
  lifted_config.dr_support = DrSupport::Samples;
  PlannerProblems condensed(PlannerKind::Drcmpc, starved, model);
  PlannerProblems lifted(PlannerKind::Drcmpc, lifted_config, model);
  ASSERT_FALSE(condensed.lifted());
  ASSERT_TRUE(lifted.lifted());
  Situation s;
  s.request = inst.request;
  s.request.obstacles.resize(1);
  s.d_safe = *inst.request.d_safe;
  s.alpha = *inst.request.alpha;
  s.v_ref = starved.v_ref;
  s.epsilon = Eigen::VectorXd::Constant(starved.horizon, inst.epsilon);
  {
    PlanResponse out;
    SolveLadder ladder(condensed, s, out);
    EXPECT_FALSE(ladder.climb()) << describe(out);
    ASSERT_EQ(out.attempts.size(), 2u) << describe(out);
    EXPECT_EQ(out.attempts[1].kind, "soft") << describe(out);
    for (const PlanAttempt& a : out.attempts)
      EXPECT_EQ(a.kind.rfind("lifted_", 0), std::string::npos);
  }
  condensed.resetWarmStart();
  PlanResponse out;
  SolveLadder ladder(condensed, s, out, &lifted);
  ASSERT_TRUE(ladder.climb()) << describe(out);
  EXPECT_TRUE(out.status == PlanStatus::Solved || out.status == PlanStatus::SolvedSoft)
      << describe(out);
  // cold (max_iterations), then the lifted rungs; the condensed soft rung is skipped.
  ASSERT_GE(out.attempts.size(), 2u) << describe(out);
  EXPECT_EQ(out.attempts.front().kind, "cold") << describe(out);
  EXPECT_EQ(out.attempts[1].kind, "lifted_cold") << describe(out);
  EXPECT_EQ(out.attempts.back().status, "ok") << describe(out);
  EXPECT_EQ(out.attempts.back().kind.rfind("lifted_", 0), 0u) << describe(out);
  int sum = 0;
  for (const PlanAttempt& a : out.attempts) sum += a.iterations;
  EXPECT_EQ(sum, out.iterations);
  if (out.status == PlanStatus::Solved) {
    for (const auto& row : out.risk)
      for (double b : row) EXPECT_TRUE(std::isfinite(b) && b <= 1e-6) << b;
  }
}

// A row evaluated where its ball holds no distribution (CKME weights far outside the simplex and a
// small radius): the inner solve says so (false, counted as a failed solve, which the condensed
// rows turn into an evaluation error for Ipopt); a solvable point right after gives finite
// values and derivatives again.
TEST(EmptyBall, TheInnerSolveSignalsAnEvaluationErrorAndRecovers) {
  Eigen::MatrixXd Y(5, 2);
  Y << 0, 0, 0.3, 0, 0, 0.4, 0.5, 0.5, 1, 0;
  const Eigen::MatrixXd phi = embeddingFeatures(RbfKernel(0.4).gram(Y), {});
  SmoothedCertificate cert;
  cert.setFeatures(phi);
  cert.setParameters(0.01, 0.1, 1e-3);
  const Eigen::VectorXd c = (Eigen::VectorXd(5) << -0.2, -0.1, -0.3, -0.4, -0.05).finished();
  Eigen::VectorXd far(5);
  far << 6, -5, 0, 0, 0;  // sums to one, far from every distribution
  const long before = SmoothedCertificate::failedSolvesInProcess();
  EXPECT_FALSE(cert.solve(c, phi.transpose() * far));
  EXPECT_EQ(cert.takeFailedSolves(), 1);
  EXPECT_EQ(cert.takeFailedSolves(), 0);
  EXPECT_EQ(SmoothedCertificate::failedSolvesInProcess() - before, 1);
  const Eigen::VectorXd uniform = Eigen::VectorXd::Constant(5, 0.2);
  ASSERT_TRUE(cert.solve(c, phi.transpose() * uniform));
  EXPECT_TRUE(std::isfinite(cert.value()));
  EXPECT_LE(cert.value(), c.maxCoeff() + cert.gap());
  EXPECT_TRUE(cert.gradientC().allFinite());
  EXPECT_TRUE(cert.gradientB().allFinite());
  Eigen::VectorXd grad;
  Eigen::MatrixXd hess;
  cert.chain(Eigen::MatrixXd::Identity(5, 5), Eigen::MatrixXd::Zero(phi.cols(), 5), grad, hess);
  EXPECT_TRUE(grad.allFinite());
  EXPECT_TRUE(hess.allFinite());
  EXPECT_EQ(cert.takeFailedSolves(), 0);
}

}  // namespace
}  // namespace drcmpc::test
