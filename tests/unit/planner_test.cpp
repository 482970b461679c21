// The three planners end to end on Scenario I and II: status, dynamics, bounds, safety (point
// constraints for NMPC/CMPC, the certified DR-CVaR bound for DRCMPC), receding-horizon warm
// starts, the fallback path and request validation (one test per rule).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "core/planner/planner.h"
#include "core/planner/request_validation.h"
#include "describe_response.h"
#include "oracle_gtest.h"
#include "test_fixtures.h"

namespace drcmpc {
// Readable statuses in failure messages.
inline void PrintTo(PlanStatus s, std::ostream* os) { *os << toString(s); }
}  // namespace drcmpc

namespace drcmpc::test {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

static_assert(noexcept(std::declval<PlannerSuite&>().plan(std::declval<const PlanRequest&>())),
              "PlannerSuite::plan must be noexcept");
static_assert(noexcept(std::declval<Planner&>().plan(std::declval<const PlanRequest&>())),
              "Planner::plan must be noexcept");

std::shared_ptr<const FittedCkme> sharedCkme() {
  static const auto m = fixtureCkme();
  return m;
}

// Scenario I's request, asking for the DR support so that the oracle checks the reachable cells
// too (without it, it checks the samples' part of the support).
PlanRequest scenarioOne(const std::string& planner) {
  PlanRequest r = scenarioOneRequest(planner);
  r.report_support = true;
  return r;
}

// A solved plan also goes through the independent oracle (tests/oracle, docs/testing.md): its
// own simulation, predictions and worst-case CVaR, not the planner's numbers.
void checkWithOracle(const PlanRequest& req, const PlanResponse& r, const PlannerConfig& c,
                     const CkmeModel* model = nullptr) {
  oracle::expectOracleAccepts(model ? model : &sharedCkme()->model(), req, c, r);
}

// Every property a solved plan must have, whatever the planner.
void checkPlan(const PlanRequest& req, const PlanResponse& r, const PlannerConfig& c) {
  checkWithOracle(req, r, c);
  const int N = c.horizon;
  ASSERT_EQ(r.states.size(), static_cast<size_t>(N + 1)) << describe(r);
  ASSERT_EQ(r.controls.size(), static_cast<size_t>(N)) << describe(r);
  EXPECT_EQ(r.states[0], req.ego);
  EXPECT_EQ(r.planner, req.planner);
  EXPECT_EQ(r.request_id, req.request_id);
  const BicycleModel model;
  for (int k = 0; k < N; ++k) {
    const State next = model.step(r.states[k], r.controls[k]);
    EXPECT_LT((r.states[k + 1] - next).cwiseAbs().maxCoeff(), 1e-6)
        << req.planner << ": dynamics violated at step " << k;
    for (int j = 0; j < 2; ++j) {
      EXPECT_GE(r.controls[k][j], c.control_bounds.lo[j] - 1e-7) << "u(" << k << ")[" << j << "]";
      EXPECT_LE(r.controls[k][j], c.control_bounds.hi[j] + 1e-7) << "u(" << k << ")[" << j << "]";
    }
    for (int j = 0; j < 4; ++j) {
      EXPECT_GE(r.states[k + 1][j], c.state_bounds.lo[j] - 1e-7)
          << "x(" << k + 1 << ")[" << j << "]";
      EXPECT_LE(r.states[k + 1][j], c.state_bounds.hi[j] + 1e-7)
          << "x(" << k + 1 << ")[" << j << "]";
    }
  }
  ASSERT_EQ(r.obstacles.size(), req.obstacles.size());
  for (size_t o = 0; o < req.obstacles.size(); ++o) {
    EXPECT_EQ(r.obstacles[o].id, req.obstacles[o].id);
    ASSERT_EQ(r.obstacles[o].predicted.size(), static_cast<size_t>(N));
    EXPECT_EQ(r.obstacles[o].predictor,
              std::string(req.planner == "nmpc" ? "constant_velocity" : "ckme"));
  }
  EXPECT_TRUE(std::isfinite(r.cost));
  EXPECT_GE(r.solve_ms, 0.0);
}

// NMPC and CMPC: ||p(i) - p_obs(i)||^2 >= d_safe at the returned predictions.
void checkPointSafety(const PlanResponse& r, double d_safe) {
  for (size_t o = 0; o < r.obstacles.size(); ++o)
    for (size_t i = 1; i < r.states.size(); ++i) {
      const double d2 = (r.states[i].head<2>() - r.obstacles[o].predicted[i - 1]).squaredNorm();
      EXPECT_GE(d2, d_safe - 1e-6) << r.planner << " obstacle " << o << " step " << i;
    }
}

// DRCMPC: one row of N certified bounds per obstacle, each finite (-inf would be a vacuous
// constraint) and <= 0 (to solver tolerance).
void checkRisk(const PlanResponse& r, size_t obstacles, int N, double eps) {
  ASSERT_EQ(r.risk.size(), obstacles) << describe(r);
  for (size_t o = 0; o < obstacles; ++o) {
    ASSERT_EQ(r.risk[o].size(), static_cast<size_t>(N));
    for (int i = 0; i < N; ++i) {
      const double b = r.risk[o][static_cast<size_t>(i)];
      EXPECT_TRUE(std::isfinite(b)) << "obstacle " << o << " step " << i + 1 << ": " << b;
      EXPECT_LE(b, 1e-6) << "obstacle " << o << " step " << i + 1;
    }
  }
  ASSERT_EQ(r.epsilon.size(), static_cast<size_t>(N));
  for (double e : r.epsilon) EXPECT_EQ(e, eps);
}

class PlannerScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(PlannerScenario, ScenarioOne) {
  const std::string name = GetParam();
  const PlannerConfig c = testConfig();
  PlannerSuite suite(c, sharedCkme());
  const PlanRequest req = scenarioOne(name);
  const PlanResponse r = suite.plan(req);
  ASSERT_EQ(r.status, PlanStatus::Solved) << describe(r);
  EXPECT_FALSE(r.warm_started);
  EXPECT_GT(r.iterations, 0);
  checkPlan(req, r, c);
  if (name == "drcmpc") {
    checkRisk(r, 1, c.horizon, c.epsilon);  // the default radius
    EXPECT_EQ(r.model_name, "fixture");
    EXPECT_EQ(r.model_version, 1);
  } else {
    checkPointSafety(r, c.d_safe);
    EXPECT_TRUE(r.risk.empty());
    EXPECT_TRUE(r.epsilon.empty());
  }
  if (name == "nmpc") {
    // NMPC's prediction is constant velocity: (10 + i * 0.1 * 1, 0.5).
    for (int i = 1; i <= c.horizon; ++i)
      EXPECT_LT((r.obstacles[0].predicted[static_cast<size_t>(i - 1)] -
                 Eigen::Vector2d(10.0 + 0.1 * i, 0.5))
                    .norm(),
                1e-12);
    EXPECT_EQ(r.model_name, "");
  }
}

// 10 receding-horizon steps: apply u(0), move the obstacle at constant velocity.
// With require_solved false only validity is required (fallback allowed), not convergence.
void runRecedingHorizon(const std::string& name, const PlannerConfig& c, bool require_solved) {
  const BicycleModel model;
  PlannerSuite suite(c, sharedCkme());
  PlanRequest req = scenarioOne(name);
  for (int t = 0; t < 10; ++t) {
    req.request_id = "rh-" + std::to_string(t);
    const PlanResponse r = suite.plan(req);
    ASSERT_NE(r.status, PlanStatus::Invalid) << "t = " << t << ": " << describe(r);
    if (!require_solved && r.status == PlanStatus::Fallback) {
      ASSERT_EQ(r.controls.size(), static_cast<size_t>(c.horizon));
    } else {
      ASSERT_TRUE(r.status == PlanStatus::Solved || r.status == PlanStatus::SolvedSoft)
          << "t = " << t << ": " << describe(r);
      checkPlan(req, r, c);
      if (t == 0) {
        EXPECT_FALSE(r.warm_started);
      } else if (require_solved) {
        // DRCMPC starts cold by default (PlannerConfig::dr_warm_start) and warm only when it
        // retries a failed cold solve.
        if (name != "drcmpc" || c.dr_warm_start != DrWarmStart::Cold) {
          EXPECT_TRUE(r.warm_started) << "t = " << t << ": " << describe(r);
        }
      }
    }
    req.ego = model.step(req.ego, r.controls[0]);
    req.u_prev = r.controls[0];
    for (ObstacleObservation& ob : req.obstacles) ob.state = model.step(ob.state, Control::Zero());
  }
}

// testConfig(): the 0.5 s wall-clock deadline would make this depend on machine load.
TEST_P(PlannerScenario, ScenarioOneRecedingHorizon) {
  runRecedingHorizon(GetParam(), testConfig(), true);
}

// DRCMPC's optional warm starts keep working (solved every step, warm after the first).
TEST(Planner, DrcmpcWarmStartModesStillSolveTheRecedingHorizon) {
  for (DrWarmStart w : {DrWarmStart::Primal, DrWarmStart::PrimalDual}) {
    SCOPED_TRACE(toString(w));
    PlannerConfig c = testConfig();
    c.dr_warm_start = w;
    runRecedingHorizon("drcmpc", c, true);
  }
}

// The same loop with the other supported barrier strategy (the default at the last commit).
// Convergence is not required here (fallback is a legitimate outcome), but the planner's own
// u(0), applied through its own model, must never lead to a request that it rejects.
TEST_P(PlannerScenario, ScenarioOneRecedingHorizonAdaptiveMu) {
  PlannerConfig c = testConfig();
  c.solver.mu_strategy = "adaptive";
  runRecedingHorizon(GetParam(), c, false);
}

TEST_P(PlannerScenario, ScenarioTwoTwoObstacles) {
  const std::string name = GetParam();
  const PlannerConfig c = testConfig();
  PlannerSuite suite(c, sharedCkme());
  PlanRequest req = scenarioOne(name);
  req.request_id = "scenario-2";
  req.obstacles.push_back({"obstacle-2", State(20.0, 1.5, 0.0, 1.0)});
  const PlanResponse r = suite.plan(req);
  ASSERT_EQ(r.status, PlanStatus::Solved) << describe(r);
  checkPlan(req, r, c);
  if (name == "drcmpc")
    checkRisk(r, 2, c.horizon, c.epsilon);
  else
    checkPointSafety(r, c.d_safe);
}

// An obstacle on top of the ego (same px, py). With Scenario I's obstacle speed (1 m/s) that is
// not infeasible: p(1) = p(0) + Ts v0 (cos th0, sin th0) = (1, 0.5) is fixed by x(0) and the
// obstacle is then near (0.1, 0.5), 0.9^2 = 0.81 >= d_safe = 0.5 (observed: solved, all three).
// With the ego's own heading and speed as well, the constant-velocity obstacle is at that very
// point (1, 0.5), so the hard safety row at step 1 (0 >= d_safe) cannot hold. Observed: every
// planner then returns solved_soft (the L1-softened problem converges), not fallback. (DRCMPC
// fell back to braking here until its certificates were regularised: docs/design.md, 13.)
TEST_P(PlannerScenario, ObstacleOnTopOfTheEgo) {
  const std::string name = GetParam();
  const PlannerConfig c = testConfig();
  PlannerSuite suite(c, sharedCkme());
  PlanRequest slow = scenarioOne(name);
  slow.obstacles[0].state = State(0.0, 0.5, 0.0, 1.0);
  const PlanResponse rs = suite.plan(slow);
  ASSERT_EQ(rs.status, PlanStatus::Solved) << describe(rs);
  checkPlan(slow, rs, c);
  if (name != "drcmpc") checkPointSafety(rs, c.d_safe);

  PlanRequest req = scenarioOne(name);
  req.obstacles[0].state = req.ego;  // (0, 0.5, 0, 10)
  const PlanResponse r = suite.plan(req);
  ASSERT_EQ(r.status, PlanStatus::SolvedSoft) << describe(r);
  checkPlan(req, r, c);
  EXPECT_GT(r.max_slack, 0.0);
  if (name == "nmpc") {
    // Step 1: ego (0 + 0.1 * 10, 0.5) = (1, 0.5) = obstacle: slack >= d_safe - 0 = 0.5.
    EXPECT_GE(r.max_slack, c.d_safe - 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(Planners, PlannerScenario, ::testing::Values("nmpc", "cmpc", "drcmpc"),
                         [](const auto& info) { return info.param; });

TEST(Planner, ResetWarmStartStartsCold) {
  const PlannerConfig c = testConfig();
  auto p = makePlanner(PlannerKind::Nmpc, c);
  PlanRequest req = scenarioOne("nmpc");
  PlanResponse r = p->plan(req);
  ASSERT_EQ(r.status, PlanStatus::Solved) << describe(r);
  req.ego = r.states[1];
  req.u_prev = r.controls[0];
  p->resetWarmStart();
  r = p->plan(req);
  ASSERT_EQ(r.status, PlanStatus::Solved) << describe(r);
  EXPECT_FALSE(r.warm_started);
}

TEST(Planner, RequestOverridesAreUsed) {
  const PlannerConfig c = testConfig();
  PlannerSuite suite(c, sharedCkme());
  PlanRequest req = scenarioOne("drcmpc");
  req.epsilon = 0.05;
  req.d_safe = 1.0;
  const PlanResponse r = suite.plan(req);
  ASSERT_EQ(r.status, PlanStatus::Solved) << describe(r);
  checkRisk(r, 1, c.horizon, 0.05);
  checkWithOracle(req, r, c);

  PlanRequest n = scenarioOne("nmpc");
  n.d_safe = 2.0;
  const PlanResponse rn = suite.plan(n);
  ASSERT_EQ(rn.status, PlanStatus::Solved) << describe(rn);
  checkPointSafety(rn, 2.0);
  checkWithOracle(n, rn, c);
}

TEST(Planner, EpsilonFromModel) {
  const PlannerConfig c = testConfig();
  FixtureOptions o;
  o.epsilon = 0.2;
  const auto ckme = std::make_shared<const FittedCkme>(makeFixtureModel(o));
  PlannerSuite suite(c, ckme);
  PlanRequest req = scenarioOne("drcmpc");
  req.epsilon_from_model = true;
  const PlanResponse r = suite.plan(req);
  ASSERT_EQ(r.status, PlanStatus::Solved) << describe(r);
  checkRisk(r, 1, c.horizon, 0.2);
  checkWithOracle(req, r, c, &ckme->model());
}

TEST(Planner, BrakingPlan) {
  const PlannerConfig c = testConfig();
  std::vector<Control> u;
  std::vector<State> x;
  const State x0(0.0, 0.5, 0.0, 1.0);
  brakingPlan(c, x0, u, x);
  ASSERT_EQ(u.size(), 8u);
  ASSERT_EQ(x.size(), 9u);
  EXPECT_EQ(x[0], x0);
  // v = 1: a = max(-4, -1 / 0.1 = -10) = -4 -> v 0.6, 0.2; then a = max(-4, -0.2/0.1) = -2 -> 0.
  const double expect_a[] = {-4.0, -4.0, -2.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const BicycleModel model;
  for (size_t k = 0; k < u.size(); ++k) {
    EXPECT_NEAR(u[k][kAccel], std::max(-4.0, -x[k][kV] / 0.1), 1e-12);
    EXPECT_NEAR(u[k][kAccel], expect_a[k], 1e-12) << "k = " << k;
    EXPECT_EQ(u[k][kSteer], 0.0);
    EXPECT_LE(x[k + 1][kV], x[k][kV]);
    EXPECT_GE(x[k + 1][kV], -1e-12);
    EXPECT_EQ(x[k + 1], model.step(x[k], u[k]));
  }
}

// Braking with the heading off the road axis also steers it back: theta falls to 0 (mod 2 pi)
// without crossing below it, the steering stays within its bounds, and py stops drifting.
TEST(Planner, BrakingPlanStraightensTheHeading) {
  const PlannerConfig c = testConfig();
  const BicycleModel model;
  for (double theta0 : {0.05, 0.3, 2.0 * std::numbers::pi - 0.1}) {
    SCOPED_TRACE(theta0);
    std::vector<Control> u;
    std::vector<State> x;
    brakingPlan(c, State(0.0, 1.9, theta0, 10.0), u, x);
    ASSERT_EQ(u.size(), 8u);
    for (size_t k = 0; k < u.size(); ++k) {
      EXPECT_GE(u[k][kSteer], c.control_bounds.lo[kSteer]);
      EXPECT_LE(u[k][kSteer], c.control_bounds.hi[kSteer]);
      EXPECT_EQ(x[k + 1], model.step(x[k], u[k]));
    }
    // Off by 0.05 rad at 10 m/s the heading is straight after one step; by 0.3 rad the
    // steering saturates and takes longer, but the heading is straight by the horizon's end.
    const double off = std::min(x.back()[kTheta], 2.0 * std::numbers::pi - x.back()[kTheta]);
    EXPECT_LT(off, 1e-9);
    if (theta0 < 1.0) {
      for (size_t k = 1; k < x.size(); ++k) EXPECT_GE(x[k][kTheta], -1e-12);
      EXPECT_EQ(x[x.size() - 1][kPy], x[x.size() - 2][kPy]);  // no more lateral drift
    }
  }
}

// An ego on the road's edge heading outwards (py = 2, theta > 0, e.g. after a fallback):
// py(1) = 2 + Ts v sin(theta) > 2 is fixed by x(0), and with theta >= 0 py cannot decrease.
// The planner widens py's bound to py(1) for this solve instead of declaring the problem
// infeasible (before: every planner fell back to braking, and kept doing so).
TEST_P(PlannerScenario, EgoOnTheRoadEdgeHeadingOut) {
  const std::string name = GetParam();
  const PlannerConfig c = testConfig();
  PlannerSuite suite(c, sharedCkme());
  PlanRequest req = scenarioOne(name);
  req.ego = State(0.0, 2.0, 0.05, 10.0);
  req.obstacles[0].state = State(10.0, 0.5, 0.0, 1.0);
  const PlanResponse r = suite.plan(req);
  ASSERT_EQ(r.status, PlanStatus::Solved) << describe(r);
  const double py1 = BicycleModel{}.step(req.ego, Control::Zero())[kPy];
  ASSERT_GT(py1, 2.0);
  for (size_t k = 1; k < r.states.size(); ++k) {
    EXPECT_LE(r.states[k][kPy], py1 + 1e-7) << "step " << k;
    EXPECT_GE(r.states[k][kTheta], -1e-7) << "step " << k;
  }
  EXPECT_NEAR(r.states[1][kPy], py1, 1e-9);
  checkWithOracle(req, r, c);
}

// The fallback path itself: with an iteration budget of 1 neither problem can converge.
TEST(Planner, FallbackBrakes) {
  PlannerConfig c = testConfig();
  c.solver.max_iterations = 1;
  c.solver.acceptable_tolerance = 1e-8;
  PlannerSuite suite(c, sharedCkme());
  for (const char* name : {"nmpc", "cmpc", "drcmpc"}) {
    SCOPED_TRACE(name);
    const PlanRequest req = scenarioOne(name);
    const PlanResponse r = suite.plan(req);
    ASSERT_EQ(r.status, PlanStatus::Fallback) << describe(r);
    EXPECT_FALSE(r.message.empty());
    ASSERT_EQ(r.controls.size(), 8u);
    ASSERT_EQ(r.states.size(), 9u);
    EXPECT_EQ(r.states[0], req.ego);
    for (size_t k = 0; k < r.controls.size(); ++k) {
      // v0 = 10: -v/Ts = -100, so a = -4 throughout (10 -> 6.8 in 8 steps).
      EXPECT_EQ(r.controls[k][kAccel], std::max(-4.0, -r.states[k][kV] / 0.1));
      EXPECT_EQ(r.controls[k][kSteer], 0.0);
      EXPECT_LE(r.states[k + 1][kV], r.states[k][kV]);
    }
    EXPECT_NEAR(r.states[8][kV], 10.0 - 8 * 0.4, 1e-12);
    // The ladder's log: the hard and the soft solve, then the braking plan.
    ASSERT_EQ(r.attempts.size(), 3u);
    EXPECT_EQ(r.attempts[0].kind, "cold");
    EXPECT_EQ(r.attempts[0].status, "max_iterations");
    EXPECT_EQ(r.attempts[1].kind, "soft");
    EXPECT_EQ(r.attempts[2].kind, "braking");
    EXPECT_EQ(r.attempts[2].status, "ok");
    EXPECT_EQ(r.attempts[0].iterations + r.attempts[1].iterations, r.iterations);
    ASSERT_EQ(r.obstacles.size(), 1u);
    EXPECT_EQ(r.obstacles[0].predictor, "constant_velocity");
    EXPECT_TRUE(r.risk.empty());
  }
}

// ---- invalid requests: one rule per test ----

PlanResponse planWith(const PlanRequest& req, std::shared_ptr<const FittedCkme> m = sharedCkme()) {
  PlannerSuite suite(testConfig(), std::move(m));
  return suite.plan(req);
}

void expectInvalid(const PlanResponse& r, const std::string& field) {
  EXPECT_EQ(r.status, PlanStatus::Invalid) << describe(r);
  EXPECT_EQ(r.field, field) << describe(r);
  EXPECT_FALSE(r.message.empty());
  EXPECT_NE(r.message.find(field), std::string::npos) << r.message;
  EXPECT_TRUE(r.controls.empty());
  EXPECT_TRUE(r.states.empty());
}

template <class Edit>
void expectInvalidFor(const std::string& field, Edit edit, const char* planner = "nmpc") {
  PlanRequest req = scenarioOne(planner);
  edit(req);
  expectInvalid(planWith(req), field);
}

TEST(PlannerInvalid, EgoPxNaN) {
  expectInvalidFor("ego.px", [](PlanRequest& r) { r.ego[kPx] = kNaN; });
}
TEST(PlannerInvalid, EgoVInf) {
  expectInvalidFor("ego.v", [](PlanRequest& r) { r.ego[kV] = kInf; });
}
TEST(PlannerInvalid, EgoPyOutsideBounds) {
  expectInvalidFor("ego.py", [](PlanRequest& r) { r.ego[kPy] = 3.0; });  // [0, 2]
}
TEST(PlannerInvalid, EgoThetaNegative) {
  expectInvalidFor("ego.theta", [](PlanRequest& r) { r.ego[kTheta] = -0.1; });
}
TEST(PlannerInvalid, EgoVAboveLimit) {
  expectInvalidFor("ego.v", [](PlanRequest& r) { r.ego[kV] = 16.0; });  // <= 15
}
TEST(PlannerInvalid, UPrevAccelOutsideBounds) {
  expectInvalidFor("u_prev.a", [](PlanRequest& r) { r.u_prev[kAccel] = 5.0; });  // [-4, 4]
}
TEST(PlannerInvalid, UPrevDeltaNaN) {
  expectInvalidFor("u_prev.delta", [](PlanRequest& r) { r.u_prev[kSteer] = kNaN; });
}
TEST(PlannerInvalid, ObstaclePxNaN) {
  expectInvalidFor("obstacles[0].px", [](PlanRequest& r) { r.obstacles[0].state[kPx] = kNaN; });
}
TEST(PlannerInvalid, ObstacleNegativeSpeed) {
  expectInvalidFor("obstacles[0].v", [](PlanRequest& r) { r.obstacles[0].state[kV] = -0.5; });
}
TEST(PlannerInvalid, DuplicateObstacleIds) {
  expectInvalidFor("obstacles[1].id", [](PlanRequest& r) {
    r.obstacles.push_back({"obstacle-1", State(20.0, 1.5, 0.0, 1.0)});
  });
}
TEST(PlannerInvalid, TooManyObstacles) {
  expectInvalidFor("obstacles", [](PlanRequest& r) {
    r.obstacles.clear();
    for (int o = 0; o < 17; ++o)  // max_obstacles = 16
      r.obstacles.push_back(
          {std::string(1, static_cast<char>('a' + o)), State(10.0 + 5.0 * o, 1.5, 0.0, 1.0)});
  });
}
TEST(PlannerInvalid, BoundaryValuesAreAccepted) {
  // Every limit itself is inside: 16 obstacles, py = 2, theta = 0, v = 15, a = -4, delta = 0.5,
  // epsilon = 0, alpha just inside (0, 1), v_ref = 0.
  PlanRequest r = scenarioOne("drcmpc");
  r.obstacles.clear();
  for (int o = 0; o < 16; ++o)
    r.obstacles.push_back(
        {std::string(1, static_cast<char>('a' + o)), State(10.0 + 5.0 * o, 1.5, 0.0, 0.0)});
  r.ego = State(0.0, 2.0, 0.0, 15.0);
  r.u_prev = Control(-4.0, 0.5);
  r.epsilon = 0.0;
  r.alpha = 1e-9;
  r.v_ref = 0.0;
  r.d_safe = 1e-12;
  const auto err = validateRequest(r, PlannerConfig{});
  EXPECT_FALSE(err.has_value()) << err->field << ": " << err->message;
}
TEST(PlannerInvalid, DSafeZero) {
  expectInvalidFor("d_safe", [](PlanRequest& r) { r.d_safe = 0.0; });
}
TEST(PlannerInvalid, DSafeNegative) {
  expectInvalidFor("d_safe", [](PlanRequest& r) { r.d_safe = -1.0; });
}
TEST(PlannerInvalid, AlphaZero) {
  expectInvalidFor(
      "alpha", [](PlanRequest& r) { r.alpha = 0.0; }, "drcmpc");
}
TEST(PlannerInvalid, AlphaOne) {
  expectInvalidFor(
      "alpha", [](PlanRequest& r) { r.alpha = 1.0; }, "drcmpc");
}
TEST(PlannerInvalid, AlphaAboveOne) {
  expectInvalidFor(
      "alpha", [](PlanRequest& r) { r.alpha = 1.5; }, "drcmpc");
}
TEST(PlannerInvalid, EpsilonNegative) {
  expectInvalidFor(
      "epsilon", [](PlanRequest& r) { r.epsilon = -0.1; }, "drcmpc");
}
TEST(PlannerInvalid, VRefNaN) {
  expectInvalidFor("v_ref", [](PlanRequest& r) { r.v_ref = kNaN; });
}
TEST(PlannerInvalid, UnknownPlanner) {
  expectInvalidFor("planner", [](PlanRequest& r) { r.planner = "foo"; });
}
TEST(PlannerInvalid, CmpcWithoutAModel) {
  PlannerSuite suite(testConfig(), nullptr);
  EXPECT_FALSE(suite.hasModel());
  expectInvalid(suite.plan(scenarioOne("cmpc")), "planner");
  expectInvalid(suite.plan(scenarioOne("drcmpc")), "planner");
  // NMPC needs no model.
  EXPECT_EQ(suite.plan(scenarioOne("nmpc")).status, PlanStatus::Solved);
}
TEST(PlannerInvalid, EpsilonFromModelWithoutCalibratedEpsilons) {
  CkmeModel m = makeFixtureModel(FixtureOptions{});
  for (CkmeStepData& s : m.steps) s.epsilon.reset();
  auto ckme = std::make_shared<const FittedCkme>(std::move(m));
  PlanRequest req = scenarioOne("drcmpc");
  req.epsilon_from_model = true;
  expectInvalid(planWith(req, ckme), "epsilon");
}
TEST(PlannerInvalid, InvalidResponseCarriesTheRequestId) {
  PlanRequest req = scenarioOne("nmpc");
  req.ego[kPx] = kNaN;
  const PlanResponse r = planWith(req);
  EXPECT_EQ(r.request_id, "scenario-1");
  EXPECT_EQ(r.planner, "nmpc");
}

TEST(PlannerFactory, CkmePlannersNeedAModel) {
  EXPECT_THROW(makePlanner(PlannerKind::Cmpc, PlannerConfig{}), std::invalid_argument);
  EXPECT_THROW(makePlanner(PlannerKind::Drcmpc, PlannerConfig{}), std::invalid_argument);
  EXPECT_NO_THROW(makePlanner(PlannerKind::Nmpc, PlannerConfig{}));
  EXPECT_EQ(plannerKindFromName("drcmpc"), PlannerKind::Drcmpc);
  EXPECT_THROW(plannerKindFromName("foo"), std::invalid_argument);
}

}  // namespace
}  // namespace drcmpc::test
