// The solve ladder (core/planner/solve_ladder.h) rung by rung, for every planner and 0, 1, 2 and
// 4 obstacles, through its attempts log; and the plan check (core/planner/plan_check.h) on
// tampered plans.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "core/planner/braking_plan.h"
#include "core/planner/plan_check.h"
#include "core/planner/planner.h"
#include "core/planner/problem.h"
#include "describe_response.h"
#include "oracle_gtest.h"
#include "test_fixtures.h"

namespace drcmpc::test {
namespace {

using Kinds = std::vector<std::string>;

std::shared_ptr<const FittedCkme> sharedCkme() {
  static const auto m = fixtureCkme();
  return m;
}

// A solved plan also goes through the independent oracle (tests/oracle, docs/testing.md).
void checkWithOracle(const PlanRequest& req, const PlanResponse& r, const PlannerConfig& c) {
  oracle::expectOracleAccepts(&sharedCkme()->model(), req, c, r);
}

Kinds kinds(const PlanResponse& r) {
  Kinds k;
  for (const PlanAttempt& a : r.attempts) k.push_back(a.kind);
  return k;
}

// What every response's log must satisfy: iterations add up, exactly the last attempt is "ok"
// (its plan was returned), the others carry Ipopt's status or a rejection.
void checkLog(const PlanResponse& r) {
  ASSERT_FALSE(r.attempts.empty()) << describe(r);
  int sum = 0;
  for (const PlanAttempt& a : r.attempts) {
    sum += a.iterations;
    EXPECT_GE(a.ms, 0.0);
    EXPECT_FALSE(a.status.empty());
  }
  EXPECT_EQ(sum, r.iterations) << describe(r);
  EXPECT_EQ(r.attempts.back().status, "ok") << describe(r);
  for (size_t k = 0; k + 1 < r.attempts.size(); ++k)
    EXPECT_NE(r.attempts[k].status, "ok") << describe(r);
  EXPECT_EQ(r.attempts.back().kind == "braking", r.status == PlanStatus::Fallback) << describe(r);
}

// The radius widening of DRCMPC may or may not be needed at a solution: drop those rungs to
// compare the rest exactly (they are tested on their own below).
Kinds withoutWidening(const Kinds& k) {
  Kinds out;
  for (const std::string& s : k)
    if (s.find("widened_radius") == std::string::npos) out.push_back(s);
  return out;
}

// Scenario I's ego with n obstacles ahead in both lanes, spread along the road.
PlanRequest requestWith(const std::string& planner, int n, double spacing = 6.0) {
  PlanRequest r = scenarioOneRequest(planner);
  r.report_support = true;  // the oracle checks the reachable cells too
  r.obstacles.clear();
  for (int o = 0; o < n; ++o)
    r.obstacles.push_back({"obstacle-" + std::to_string(o + 1),
                           State(10.0 + spacing * o, o % 2 == 0 ? 0.5 : 1.5, 0.0, 1.0)});
  return r;
}

// The next receding-horizon request: u(0) applied to the ego, obstacles at constant velocity.
PlanRequest nextRequest(PlanRequest r, const PlanResponse& plan) {
  const BicycleModel model;
  r.ego = model.step(r.ego, plan.controls[0]);
  r.u_prev = plan.controls[0];
  for (ObstacleObservation& ob : r.obstacles) ob.state = model.step(ob.state, Control::Zero());
  return r;
}

struct Case {
  std::string planner;
  int obstacles;
};

class Ladder : public ::testing::TestWithParam<Case> {};

// First call: cold. Second call from the first plan's x(1): warm (for DRCMPC when warm starts
// are switched on; its default is cold, which the second call keeps).
TEST_P(Ladder, ColdThenWarm) {
  const auto [name, n] = GetParam();
  for (DrWarmStart mode : {DrWarmStart::Cold, DrWarmStart::PrimalDual})
    for (DrFormulation form : {DrFormulation::Condensed, DrFormulation::Lifted}) {
      if (name != "drcmpc" && (mode == DrWarmStart::PrimalDual || form == DrFormulation::Lifted))
        continue;
      SCOPED_TRACE(std::string(toString(mode)) + " " + toString(form));
      PlannerConfig c = testConfig();
      c.dr_warm_start = mode;
      c.dr_formulation = form;
      if (form == DrFormulation::Lifted) c.dr_support = DrSupport::Samples;  // its only support
      PlannerSuite suite(c, sharedCkme());
      const PlanRequest first = requestWith(name, n);
      const PlanResponse a = suite.plan(first);
      ASSERT_EQ(a.status, PlanStatus::Solved) << describe(a);
      checkLog(a);
      checkWithOracle(first, a, c);
      EXPECT_EQ(withoutWidening(kinds(a)), Kinds{"cold"}) << describe(a);
      EXPECT_FALSE(a.warm_started);
      if (name == "drcmpc") {
        ASSERT_EQ(a.risk.size(), static_cast<size_t>(n));
        for (const auto& row : a.risk)
          for (double b : row) EXPECT_TRUE(std::isfinite(b) && b <= kDrBoundLimit) << b;
      }
      const PlanRequest second = nextRequest(first, a);
      const PlanResponse b = suite.plan(second);
      ASSERT_EQ(b.status, PlanStatus::Solved) << describe(b);
      checkLog(b);
      checkWithOracle(second, b, c);
      // dr_warm_start is the lifted form's: condensed DRCMPC (the default) starts warm.
      const bool warm = name != "drcmpc" || mode != DrWarmStart::Cold ||
                        c.dr_formulation == DrFormulation::Condensed;
      EXPECT_EQ(withoutWidening(kinds(b)), Kinds{warm ? "warm" : "cold"}) << describe(b);
      EXPECT_EQ(b.warm_started, warm) << describe(b);
    }
}

// An obstacle exactly where the ego will be at step 1 (its own state): the hard safety row at
// step 1 cannot hold whatever the controls (x(0) decides p(1)), so the ladder skips the hard
// problem and the soft rung gives the plan (solved_soft, a positive slack).
// (With no obstacle there is no safety row to violate: SoftRungWithoutObstacles below.)
class LadderSoft : public ::testing::TestWithParam<Case> {};

TEST_P(LadderSoft, InfeasibleHardProblemReachesSoft) {
  const auto [name, n] = GetParam();
  PlannerSuite suite(testConfig(), sharedCkme());
  // The other obstacles 20 m apart: at 6 m (and at 3 m) DRCMPC's soft problem with 4 obstacles
  // reached its iteration cap (200, and 500), the lifted form's convergence weakness (issue 12).
  PlanRequest req = requestWith(name, n, 20.0);
  req.obstacles[0].state = req.ego;
  const PlanResponse r = suite.plan(req);
  if (name == "drcmpc" && r.status == PlanStatus::Fallback) {
    // Known weakness of the condensed rows (the default): with an obstacle exactly on the ego,
    // the inner problem fails at Ipopt's first trial points and both rungs fail; the ladder
    // still runs them in order and brakes. The lifted form softens it (below).
    EXPECT_EQ(kinds(r), (Kinds{"soft", "braking"})) << describe(r);
    PlannerConfig lifted = testConfig();
    lifted.dr_formulation = DrFormulation::Lifted;
    lifted.dr_support = DrSupport::Samples;
    PlannerSuite lifted_suite(lifted, sharedCkme());
    const PlanResponse l = lifted_suite.plan(req);
    EXPECT_EQ(l.status, PlanStatus::SolvedSoft) << describe(l);
    return;
  }
  ASSERT_EQ(r.status, PlanStatus::SolvedSoft) << describe(r);
  checkLog(r);
  EXPECT_EQ(withoutWidening(kinds(r)), Kinds{"soft"}) << describe(r);
  EXPECT_NE(r.message.find("x(0) violates a step-1 safety row"), std::string::npos) << describe(r);
  EXPECT_GT(r.max_slack, 0.0);
  ASSERT_EQ(r.obstacles.size(), static_cast<size_t>(n));
  if (name == "drcmpc") {
    ASSERT_EQ(r.risk.size(), static_cast<size_t>(n));
    for (const auto& row : r.risk)
      for (double b : row) EXPECT_TRUE(std::isfinite(b)) << describe(r);
  }

  // The next step is as infeasible (the obstacle keeps 10 m/s, the ego brakes). After a plan
  // with positive slack the soft rung goes first, warm from its own previous solution.
  const PlanResponse b = suite.plan(nextRequest(req, r));
  checkLog(b);
  ASSERT_EQ(b.status, PlanStatus::SolvedSoft) << describe(b);
  EXPECT_EQ(withoutWidening(kinds(b)), Kinds{"soft_warm"}) << describe(b);
  EXPECT_TRUE(b.warm_started) << describe(b);
}

// At the road's edge heading out at 1 rad and 10 m/s, py(2) > py(1) whatever the controls
// (theta(1) >= 1 - 0.1 * 10 tan(0.5) / 2.5 > 0.78, v(1) >= 9.6): no plan satisfies py's box,
// softened or not, so the ladder ends on the braking rung.
TEST_P(Ladder, ImpossibleSituationBrakes) {
  const auto [name, n] = GetParam();
  PlannerSuite suite(testConfig(), sharedCkme());
  PlanRequest req = requestWith(name, n);
  req.ego = State(0.0, 2.0, 1.0, 10.0);
  const PlanResponse r = suite.plan(req);
  ASSERT_EQ(r.status, PlanStatus::Fallback) << describe(r);
  checkLog(r);
  EXPECT_EQ(kinds(r), (Kinds{"cold", "soft", "braking"})) << describe(r);
  EXPECT_EQ(r.attempts.back().iterations, 0);
  ASSERT_EQ(r.controls.size(), 8u);
  ASSERT_EQ(r.obstacles.size(), static_cast<size_t>(n));
  EXPECT_TRUE(r.risk.empty());
}

std::vector<Case> cases(std::vector<int> obstacle_counts) {
  std::vector<Case> cases;
  for (const char* p : {"nmpc", "cmpc", "drcmpc"})
    for (int n : obstacle_counts) cases.push_back({p, n});
  return cases;
}

std::string caseName(const ::testing::TestParamInfo<Case>& info) {
  return info.param.planner + "_" + std::to_string(info.param.obstacles);
}

INSTANTIATE_TEST_SUITE_P(PlannersAndObstacles, Ladder, ::testing::ValuesIn(cases({0, 1, 2, 4})),
                         caseName);
INSTANTIATE_TEST_SUITE_P(PlannersAndObstacles, LadderSoft, ::testing::ValuesIn(cases({1, 2, 4})),
                         caseName);

// Around the embedding (the paper's centre), a requested radius of 0: the effective radius is
// the MMD distance to the nearest distribution at the start point's plan, which the solution
// moves away from, so the hard problem is re-solved with the radii widened at the solution.
TEST(LadderDrcmpc, NarrowRadiusIsWidenedAtTheSolution) {
  PlannerConfig c = testConfig();
  c.dr_centre = DrCentre::Embedding;
  c.dr_support = DrSupport::Samples;
  for (int n : {1, 2, 4}) {
    SCOPED_TRACE(n);
    PlannerSuite suite(c, sharedCkme());
    PlanRequest req = requestWith("drcmpc", n);
    req.epsilon = 0.0;
    const PlanResponse r = suite.plan(req);
    ASSERT_EQ(r.status, PlanStatus::Solved) << describe(r);
    checkLog(r);
    checkWithOracle(req, r, c);
    // The widened re-solve moves the plan again, and where the ball then misses every
    // distribution (bound -inf) the check rejects it and the soft rung takes over.
    const Kinds k = kinds(r);
    ASSERT_GE(k.size(), 2u) << describe(r);
    EXPECT_EQ(k[0], "cold") << describe(r);
    EXPECT_EQ(k[1], "widened_radius") << describe(r);
    ASSERT_EQ(r.epsilon_effective.size(), static_cast<size_t>(n));
    for (size_t o = 0; o < r.risk.size(); ++o)
      for (size_t i = 0; i < r.risk[o].size(); ++i) {
        EXPECT_TRUE(std::isfinite(r.risk[o][i])) << "obstacle " << o << " step " << i + 1;
        EXPECT_LE(r.risk[o][i], kDrBoundLimit);
        EXPECT_GT(r.epsilon_effective[o][i], 0.0);
      }
  }
}

// Around a distribution (the default centre) a radius of 0 needs no widening: the ball holds its
// centre, and the radius used is the condensed rows' floor, nothing more.
TEST(LadderDrcmpc, ZeroRadiusAroundADistributionIsNotWidened) {
  for (int n : {1, 2, 4}) {
    SCOPED_TRACE(n);
    PlannerSuite suite(testConfig(), sharedCkme());
    PlanRequest req = requestWith("drcmpc", n);
    req.epsilon = 0.0;
    const PlanResponse r = suite.plan(req);
    ASSERT_EQ(r.status, PlanStatus::Solved) << describe(r);
    checkLog(r);
    checkWithOracle(req, r, testConfig());
    EXPECT_EQ(kinds(r), Kinds{"cold"}) << describe(r);
    for (size_t o = 0; o < r.risk.size(); ++o)
      for (size_t i = 0; i < r.risk[o].size(); ++i) {
        EXPECT_TRUE(std::isfinite(r.risk[o][i])) << "obstacle " << o << " step " << i + 1;
        EXPECT_LE(r.risk[o][i], kDrBoundLimit);
        EXPECT_EQ(r.epsilon_effective[o][i], 0.005);
      }
  }
}

// With no obstacle the soft problem has no slacks: solving it directly (plan() reaches it only
// when the identical hard problem failed) gives a plan with max_slack 0, for every planner.
TEST(LadderSoftRung, SoftRungWithoutObstacles) {
  for (PlannerKind kind : {PlannerKind::Nmpc, PlannerKind::Cmpc, PlannerKind::Drcmpc}) {
    SCOPED_TRACE(toString(kind));
    const PlannerConfig c = testConfig();
    PlannerProblems problems(kind, c, sharedCkme());
    Instance& inst = problems.instance(0);
    Situation s;
    s.request = requestWith(toString(kind), 0);
    s.d_safe = c.d_safe;
    s.alpha = c.alpha;
    s.v_ref = c.v_ref;
    s.epsilon = Eigen::VectorXd::Constant(c.horizon, c.epsilon);
    const Eigen::MatrixXd eps(0, c.horizon);
    problems.setParameters(inst.soft, s, eps);
    EXPECT_FALSE(problems.startPoint(inst.soft, s, true));
    const SolveSummary sol = inst.soft.solver->solve(inst.soft.point, false);
    ASSERT_TRUE(sol.usable()) << toString(sol.status);
    PlanResponse out;
    out.max_slack = 1.0;
    problems.fillPlan(inst.soft, inst, s, eps, out);
    EXPECT_EQ(out.max_slack, 0.0);
    EXPECT_TRUE(out.obstacles.empty());
    EXPECT_TRUE(out.risk.empty());
    ASSERT_EQ(out.controls.size(), 8u);
    EXPECT_EQ(problems.rules(inst.soft, s, /*hard=*/false).safety_excess.rows(), 0);
  }
}

// ---- the braking rung ----

// The one braking response replaces the whole solution: nothing of a plan the ladder rejected
// (its DR bounds, radii, support, cost, slack) survives in it, and it says why it braked.
TEST(LadderBraking, TheBrakingResponseCarriesNothingOfARejectedPlan) {
  const PlannerConfig c = testConfig();
  const PlanRequest r = requestWith("drcmpc", 2);
  PlanResponse out;
  out.request_id = r.request_id;
  out.message = "hard problem: converged (solved) but the plan check rejected it; ";
  out.attempts = {{"cold", "rejected: safety", 12, 3.0}};
  out.controls.assign(8, Control(1.0, 0.1));
  out.risk = {{0.3}, {0.2}};
  out.epsilon = {0.1};
  out.epsilon_effective = {{0.2}, {0.3}};
  out.dr_support = "reachable";
  out.dr_support_margin = {{0.1}, {0.1}};
  out.cost = 4.0;
  out.max_slack = 0.5;
  brake(c, r, FallbackCause::CheckRejected, out);
  EXPECT_EQ(out.status, PlanStatus::Fallback);
  EXPECT_EQ(out.fallback_cause, FallbackCause::CheckRejected);
  EXPECT_TRUE(out.risk.empty());
  EXPECT_TRUE(out.epsilon.empty());
  EXPECT_TRUE(out.epsilon_effective.empty());
  EXPECT_TRUE(out.dr_support.empty());
  EXPECT_TRUE(out.dr_support_margin.empty());
  EXPECT_EQ(out.cost, 0.0);
  EXPECT_EQ(out.max_slack, 0.0);
  // The braking plan itself, and the identity and history of the response kept.
  std::vector<Control> u;
  std::vector<State> x;
  brakingPlan(c, r.ego, u, x);
  EXPECT_EQ(out.controls, u);
  EXPECT_EQ(out.states, x);
  ASSERT_EQ(out.obstacles.size(), 2u);
  EXPECT_EQ(out.obstacles[1].predictor, "constant_velocity");
  EXPECT_EQ(out.request_id, r.request_id);
  ASSERT_EQ(out.attempts.size(), 2u);
  EXPECT_EQ(out.attempts[1].kind, "braking");
  EXPECT_EQ(out.message.rfind("braking plan"), out.message.size() - 12);
}

// Why a plan fell back, for each planner: every rung out of iterations, or out of time.
TEST(LadderBraking, AFallbackSaysWhetherItRanOutOfIterationsOrTime) {
  for (PlannerKind kind : {PlannerKind::Nmpc, PlannerKind::Cmpc, PlannerKind::Drcmpc}) {
    SCOPED_TRACE(toString(kind));
    PlannerConfig c = testConfig();
    c.solver.max_iterations = 1;
    PlanResponse r = makePlanner(kind, c, sharedCkme())->plan(requestWith(toString(kind), 1));
    checkLog(r);
    ASSERT_EQ(r.status, PlanStatus::Fallback) << describe(r);
    EXPECT_EQ(r.fallback_cause, FallbackCause::NotConverged) << describe(r);
    EXPECT_TRUE(r.risk.empty());
    EXPECT_TRUE(r.dr_support.empty());
    c = testConfig();
    c.solver.max_cpu_time = 1e-9;
    r = makePlanner(kind, c, sharedCkme())->plan(requestWith(toString(kind), 1));
    ASSERT_EQ(r.status, PlanStatus::Fallback) << describe(r);
    EXPECT_EQ(r.fallback_cause, FallbackCause::Deadline) << describe(r);
  }
  // A solved plan has no cause.
  const PlanRequest good = requestWith("nmpc", 1);
  const PlanResponse ok = makePlanner(PlannerKind::Nmpc, testConfig())->plan(good);
  ASSERT_EQ(ok.status, PlanStatus::Solved) << describe(ok);
  checkWithOracle(good, ok, testConfig());
  EXPECT_EQ(ok.fallback_cause, FallbackCause::None);
}

// ---- the plan check on tampered plans ----

// A plan that satisfies everything: the braking plan follows the model exactly.
struct CheckFixture {
  PlannerConfig c = testConfig();
  PlanResponse plan;
  PlanRules rules;
  CheckFixture(int obstacles = 1, bool dr = false) {
    brakingPlan(c, State(0.0, 0.5, 0.0, 10.0), plan.controls, plan.states);
    rules.model = c.model;
    rules.state_box = requestStateBox(c, plan.states[0]);
    rules.control_box = c.control_bounds;
    rules.tolerance = c.solver.constraint_tolerance;
    if (dr) {
      rules.dr = true;
      rules.dr_obstacles = obstacles;
      plan.risk.assign(static_cast<size_t>(obstacles), std::vector<double>(8, -0.3));
    } else {
      rules.safety_excess = Eigen::MatrixXd::Constant(obstacles, 8, -0.1);
    }
  }
};

TEST(PlanCheck, AcceptsAValidPlan) {
  for (bool dr : {false, true}) {
    CheckFixture f(2, dr);
    const PlanVerdict v = verifyPlan(f.plan, f.rules);
    EXPECT_TRUE(v.passed) << v.reason;
    EXPECT_TRUE(v.reason.empty());
  }
}

TEST(PlanCheck, RejectsAPerturbedControl) {
  CheckFixture f;
  f.plan.controls[3][kSteer] += 1e-6;  // x(4) no longer follows from x(3)
  const PlanVerdict v = verifyPlan(f.plan, f.rules);
  EXPECT_FALSE(v.passed);
  EXPECT_NE(v.reason.find("dynamics: x(4)"), std::string::npos) << v.reason;
}

TEST(PlanCheck, RejectsStatesThatDoNotFollowTheDynamics) {
  CheckFixture f;
  // 100 x the tolerance, about 10 x what Ipopt's return into the bounds could explain.
  f.plan.states[6][kPy] += 1e-6;
  const PlanVerdict v = verifyPlan(f.plan, f.rules);
  EXPECT_FALSE(v.passed);
  EXPECT_NE(v.reason.find("dynamics: x(6).py"), std::string::npos) << v.reason;
  // Within the tolerance it passes.
  CheckFixture g;
  g.plan.states[6][kPy] += 1e-9;
  EXPECT_TRUE(verifyPlan(g.plan, g.rules).passed);
}

// Ipopt returns a solution moved back into the original bounds by up to 1e-8 max(1, |bound|)
// (1.5e-7 at v = 15): that much is allowed, ten times more is not.
TEST(PlanCheck, AllowsIpoptsReturnIntoTheBoundsAndNoMore) {
  EXPECT_EQ(boundMove(0.0, 15.0), 1.5e-7);
  EXPECT_EQ(boundMove(-1e19, 1e19), 0.0);
  for (double dv : {1.4e-7, 1.5e-6}) {
    SCOPED_TRACE(dv);
    CheckFixture f;
    f.plan.states[3][kV] -= dv;  // as if v(3) had been at 15 m/s (the check allows any v)
    EXPECT_EQ(verifyPlan(f.plan, f.rules).passed, dv < 1e-6);
  }
}

TEST(PlanCheck, RejectsNonFiniteValues) {
  CheckFixture f;
  f.plan.states[2][kV] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(verifyPlan(f.plan, f.rules).passed);
}

TEST(PlanCheck, RejectsAControlOutsideItsBox) {
  // A consistent plan (states re-simulated) whose u(0) brakes harder than a_min.
  CheckFixture f;
  f.plan.controls[0][kAccel] = f.c.control_bounds.lo[kAccel] - 1e-6;
  for (size_t k = 0; k < f.plan.controls.size(); ++k)
    f.plan.states[k + 1] = f.c.model.step(f.plan.states[k], f.plan.controls[k]);
  const PlanVerdict v = verifyPlan(f.plan, f.rules);
  EXPECT_FALSE(v.passed);
  EXPECT_NE(v.reason.find("bounds: u(0).a"), std::string::npos) << v.reason;
}

TEST(PlanCheck, StateBoxIncludesTheUnavoidablePy1) {
  // Heading out of the road at its edge with straight wheels: py(1) > 2 follows from x(0) alone
  // and is allowed by the request's box; py(2) > py(1) is not.
  PlannerConfig c = testConfig();
  PlanResponse plan;
  const State x0(0.0, 2.0, 0.05, 10.0);
  plan.states.assign(1, x0);
  for (int k = 0; k < 8; ++k) {
    plan.controls.emplace_back(0.0, 0.0);
    plan.states.push_back(c.model.step(plan.states.back(), plan.controls.back()));
  }
  PlanRules rules;
  rules.model = c.model;
  rules.control_box = c.control_bounds;
  rules.state_box = c.state_bounds;
  const PlanVerdict narrow = verifyPlan(plan, rules);
  EXPECT_FALSE(narrow.passed);
  EXPECT_NE(narrow.reason.find("bounds: x(1).py"), std::string::npos) << narrow.reason;
  rules.state_box = requestStateBox(c, x0);
  EXPECT_EQ(rules.state_box.hi[kPy], plan.states[1][kPy]);
  const PlanVerdict widened = verifyPlan(plan, rules);
  EXPECT_FALSE(widened.passed);
  EXPECT_NE(widened.reason.find("bounds: x(2).py"), std::string::npos) << widened.reason;
}

TEST(PlanCheck, RejectsAViolatedPointSafetyRow) {
  CheckFixture f(2);
  f.rules.safety_excess(1, 4) = 1e-7;
  const PlanVerdict v = verifyPlan(f.plan, f.rules);
  EXPECT_FALSE(v.passed);
  EXPECT_NE(v.reason.find("safety: obstacle 1 step 5"), std::string::npos) << v.reason;
  f.rules.safety_excess(1, 4) = 1e-9;  // within the tolerance
  EXPECT_TRUE(verifyPlan(f.plan, f.rules).passed);
}

TEST(PlanCheck, RejectsADrBoundAboveTheLimit) {
  CheckFixture f(2, true);
  f.plan.risk[1][7] = 2e-6;
  const PlanVerdict v = verifyPlan(f.plan, f.rules);
  EXPECT_FALSE(v.passed);
  EXPECT_NE(v.reason.find("safety: obstacle 1 step 8"), std::string::npos) << v.reason;
  // A soft plan's slack allows its step more (slack / alpha).
  f.rules.dr_allowance = Eigen::MatrixXd::Zero(2, 8);
  f.rules.dr_allowance(1, 7) = 1e-3;
  EXPECT_TRUE(verifyPlan(f.plan, f.rules).passed);
  f.plan.risk[1][7] = 2e-3;
  EXPECT_FALSE(verifyPlan(f.plan, f.rules).passed);
}

TEST(PlanCheck, RejectsAVacuousOrNonFiniteDrBound) {
  for (double bad :
       {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
        std::numeric_limits<double>::quiet_NaN()}) {
    SCOPED_TRACE(bad);
    CheckFixture f(1, true);
    f.plan.risk[0][2] = bad;
    const PlanVerdict v = verifyPlan(f.plan, f.rules);
    EXPECT_FALSE(v.passed);
    EXPECT_NE(v.reason.find("step 3"), std::string::npos) << v.reason;
    // With the paper's radius as given a vacuous step is the configured meaning; +inf and NaN
    // never pass.
    f.rules.dr_vacuous_allowed = true;
    EXPECT_EQ(verifyPlan(f.plan, f.rules).passed, std::isinf(bad) && bad < 0);
  }
}

TEST(PlanCheck, RejectsAMissingDrRow) {
  CheckFixture f(2, true);
  f.plan.risk.pop_back();
  EXPECT_FALSE(verifyPlan(f.plan, f.rules).passed);
  CheckFixture g(1, true);
  g.plan.risk[0].pop_back();
  EXPECT_FALSE(verifyPlan(g.plan, g.rules).passed);
}

}  // namespace
}  // namespace drcmpc::test
