// The oracle's own tests: its worst case against brute force on tiny supports, its simulator
// against a hand-computed step, its boxes and CKME weights against their definitions, and that a
// solved plan passes while a deliberately broken one fails (one break at a time).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "config_view.h"
#include "core/planner/planner.h"
#include "io/model_json.h"
#include "oracle.h"
#include "oracle_gtest.h"
#include "test_fixtures.h"
#include "worst_case.h"

namespace drcmpc::oracle {
namespace {

TEST(OracleCvar, HandExample) {
  // alpha = 0.25 over losses (3, 1, 2) with p = (0.1, 0.6, 0.3): the tail is 0.1 at 3 and 0.15
  // at 2, mean (0.3 + 0.3) / 0.25 = 2.4.
  EXPECT_NEAR(discreteCvar(Eigen::Vector3d(3, 1, 2), Eigen::Vector3d(0.1, 0.6, 0.3), 0.25), 2.4,
              1e-12);
  // A point mass: CVaR is its loss.
  EXPECT_NEAR(discreteCvar(Eigen::Vector3d(3, 1, 2), Eigen::Vector3d(0, 1, 0), 0.1), 1.0, 1e-12);
}

TEST(OracleCvar, SimplexProjectionIsTheNearestPoint) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int t = 0; t < 200; ++t) {
    Eigen::VectorXd v(5);
    for (int j = 0; j < 5; ++j) v[j] = n(rng);
    const Eigen::VectorXd x = projectOntoScaledSimplex(v, 0.7);
    EXPECT_NEAR(x.sum(), 0.7, 1e-12);
    EXPECT_GE(x.minCoeff(), 0.0);
    // Nearer than any random point of the scaled simplex.
    for (int k = 0; k < 20; ++k) {
      Eigen::VectorXd y(5);
      for (int j = 0; j < 5; ++j) y[j] = std::abs(n(rng));
      y *= 0.7 / y.sum();
      EXPECT_LE((x - v).norm(), (y - v).norm() + 1e-12);
    }
  }
}

// Brute force: every distribution on a grid of the simplex (step 1/steps), in the ball, its CVaR.
double gridWorstCase(const WorstCaseInput& in, int steps) {
  double best = -std::numeric_limits<double>::infinity();
  const Eigen::Index m = in.l.size();
  Eigen::VectorXi k = Eigen::VectorXi::Zero(m);
  std::function<void(Eigen::Index, int)> rec = [&](Eigen::Index j, int left) {
    if (j == m - 1) {
      k[j] = left;
      const Eigen::VectorXd p = k.cast<double>() / steps;
      const Eigen::VectorXd d = p - in.c;
      if (d.dot(in.K * d) <= in.epsilon * in.epsilon)
        best = std::max(best, discreteCvar(in.l, p, in.alpha));
      return;
    }
    for (int a = 0; a <= left; ++a) {
      k[j] = a;
      rec(j + 1, left - a);
    }
  };
  rec(0, steps);
  return best;
}

TEST(OracleWorstCase, MatchesBruteForceOnTinySupports) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int active = 0;
  for (int t = 0; t < 40; ++t) {
    const int m = t % 2 == 0 ? 3 : 4;
    WorstCaseInput in;
    Eigen::MatrixXd X(m, 2);
    for (int j = 0; j < m; ++j) X.row(j) << u(rng), u(rng);
    const double length = 0.05 + 0.3 * u(rng);
    in.K.resize(m, m);
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b)
        in.K(a, b) = std::exp(-(X.row(a) - X.row(b)).squaredNorm() / (2 * length * length));
    in.l.resize(m);
    for (int j = 0; j < m; ++j) in.l[j] = u(rng) - 0.5;
    in.c = Eigen::VectorXd::Constant(m, 0.0);
    for (int j = 0; j < m; ++j) in.c[j] = u(rng);
    in.c /= in.c.sum();
    in.epsilon = 0.005 + 0.08 * u(rng);
    in.alpha = t % 3 == 0 ? 0.1 : 0.3;
    const WorstCaseResult w = worstCaseCvar(in);
    const double grid = gridWorstCase(in, m == 3 ? 200 : 60);
    SCOPED_TRACE("instance " + std::to_string(t));
    // The grid's points are distributions in the ball: none beats the dual bound, and the
    // oracle's primal is no worse than the grid's best (less the grid's resolution).
    EXPECT_LE(grid, w.upper + 1e-9);
    EXPECT_GE(w.lower, grid - (m == 3 ? 2e-3 : 5e-3));
    EXPECT_LE(w.lower, w.upper + 1e-9);
    EXPECT_LE(w.upper - w.lower, 1e-4) << "lower " << w.lower << " upper " << w.upper;
    // The primal's distribution is in the simplex and the ball, and attains the value.
    ASSERT_EQ(w.p.size(), m);
    EXPECT_GE(w.p.minCoeff(), 0.0);
    EXPECT_NEAR(w.p.sum(), 1.0, 1e-12);
    const Eigen::VectorXd d = w.p - in.c;
    EXPECT_LE(d.dot(in.K * d), in.epsilon * in.epsilon);
    EXPECT_NEAR(discreteCvar(in.l, w.p, in.alpha), w.lower, 1e-12);
    if (w.lower < in.l.maxCoeff() - 1e-6) ++active;
  }
  EXPECT_GE(active, 10)
      << "too few instances where the ball, not the support, limits the worst case";
}

TEST(OracleWorstCase, ZeroRadiusIsTheCentresCvarAndAHugeOneTheLargestLoss) {
  WorstCaseInput in;
  in.l = Eigen::Vector3d(-1.0, 0.5, 0.2);
  in.c = Eigen::Vector3d(0.7, 0.1, 0.2);
  in.K = Eigen::Matrix3d::Identity();
  in.alpha = 0.1;
  in.epsilon = 0.0;
  WorstCaseResult w = worstCaseCvar(in);
  EXPECT_NEAR(w.lower, 0.5, 1e-12);  // the tail 0.1 sits on the 0.5 loss
  in.alpha = 0.25;
  w = worstCaseCvar(in);
  EXPECT_NEAR(w.lower, (0.1 * 0.5 + 0.15 * 0.2) / 0.25, 1e-9);
  in.epsilon = 10.0;
  w = worstCaseCvar(in);
  EXPECT_NEAR(w.lower, 0.5, 1e-9);
  EXPECT_NEAR(w.upper, 0.5, 1e-9);
}

TEST(OracleSimulator, HandComputedStep) {
  // x0 = (1, 0.5, 0.1, 10), u = (2, 0.2), Ts = 0.1, L = 2.5:
  //   px = 1 + 0.1 * 10 cos 0.1 = 1.995004165...; py = 0.5 + 1 sin 0.1 = 0.599833416...
  //   theta = 0.1 + 0.1 * 10 tan(0.2) / 2.5 = 0.181084014...; v = 10 + 0.2 = 10.2
  const auto x = resimulate(State(1.0, 0.5, 0.1, 10.0), {Control(2.0, 0.2)}, 0.1, 2.5);
  ASSERT_EQ(x.size(), 2u);
  EXPECT_NEAR(x[1][0], 1.9950041652780258, 1e-12);
  EXPECT_NEAR(x[1][1], 0.5998334166468282, 1e-12);
  EXPECT_NEAR(x[1][2], 0.1 + std::tan(0.2) / 2.5, 1e-12);
  EXPECT_NEAR(x[1][2], 0.18108401420346901, 1e-12);
  EXPECT_NEAR(x[1][3], 10.2, 1e-12);
}

TEST(OracleReachable, APointMassWithoutControlMovesAtConstantVelocity) {
  ClassLimits still;
  still.a_min = still.a_max = 0.0;
  still.steer_max = 0.0;
  const auto boxes = reachableBoxes(State(10.0, 0.5, 0.0, 2.0), still, 0.1, 8);
  for (int i = 1; i <= 8; ++i) {
    const Box& b = boxes[static_cast<size_t>(i - 1)];
    EXPECT_NEAR(b.lo[0], 10.0 + 0.2 * i, 1e-12);
    EXPECT_NEAR(b.hi[0], 10.0 + 0.2 * i, 1e-12);
    EXPECT_NEAR(b.lo[1], 0.5, 1e-12);
    EXPECT_NEAR(b.hi[1], 0.5, 1e-12);
  }
  // With the car's limits: step 1 is fixed by the state, step 2 spreads by the speed's range.
  const auto car = reachableBoxes(State(10.0, 0.5, 0.0, 2.0), ClassLimits{}, 0.1, 2);
  EXPECT_NEAR(car[0].lo[0], 10.2, 1e-12);
  EXPECT_NEAR(car[0].hi[0], 10.2, 1e-12);
  EXPECT_NEAR(car[1].lo[0], 10.2 + 0.1 * 1.6 * std::cos(0.1 * 2.0 * std::tan(0.5) / 2.5), 1e-12);
  EXPECT_NEAR(car[1].hi[0], 10.2 + 0.1 * 2.4, 1e-12);
}

TEST(OracleCkme, WeightsSolveTheRegularisedSystem) {
  const CkmeModel model = test::fixtureCkme()->model();
  const CkmeStepData& st = model.steps[2];
  const Eigen::VectorXd z = st.Z.row(1).transpose() + Eigen::VectorXd::Constant(st.Z.cols(), 0.05);
  const Eigen::VectorXd beta = ckmeWeights(model, 3, z);
  const Eigen::Index n = st.Z.rows();
  const double l = st.input_length_scale;
  for (Eigen::Index a = 0; a < n; ++a) {
    double row = n * model.lambda * beta[a];
    for (Eigen::Index b = 0; b < n; ++b)
      row += std::exp(-(st.Z.row(a) - st.Z.row(b)).squaredNorm() / (2 * l * l)) * beta[b];
    EXPECT_NEAR(row, std::exp(-(st.Z.row(a).transpose() - z).squaredNorm() / (2 * l * l)), 1e-10);
  }
}

// ---- plans ----

std::shared_ptr<const FittedCkme> model() {
  static const auto m = test::fixtureCkme();
  return m;
}

PlanResponse solve(PlannerSuite& suite, PlanRequest& req) {
  req.report_support = true;
  return suite.plan(req);
}

class OraclePlans : public ::testing::Test {
 protected:
  PlannerConfig config = test::testConfig();
  OracleConfig view = oracleConfig(config);
};

TEST_F(OraclePlans, SolvedPlansOfEveryPlannerPass) {
  PlannerSuite suite(config, model());
  for (const char* planner : {"nmpc", "cmpc", "drcmpc"}) {
    SCOPED_TRACE(planner);
    PlanRequest req = test::scenarioOneRequest(planner);
    req.obstacles.push_back({"obstacle-2", State(20.0, 1.5, 0.0, 1.0)});
    const PlanResponse r = solve(suite, req);
    ASSERT_EQ(r.status, PlanStatus::Solved) << r.message;
    const OracleVerdict v = checkSolvedPlan(&model()->model(), req, view, r);
    EXPECT_TRUE(v.ok) << v.why;
    if (std::string(planner) == "drcmpc") {
      ASSERT_EQ(v.dr.size(), 16u);
      for (const DrStepCheck& s : v.dr) {
        EXPECT_TRUE(s.cells_checked) << "obstacle " << s.obstacle << " step " << s.step;
        EXPECT_LE(s.primal, s.dual + 1e-9);
      }
    }
  }
}

// Every model form (residual or position outputs, ego-relative or absolute frame) under every
// DR configuration (support, centre, formulation): each solved plan passes.
TEST_F(OraclePlans, EveryModelFormAndDrConfiguration) {
  int checked = 0, tried = 0;
  for (CkmeOutput output : {CkmeOutput::ResidualCv, CkmeOutput::Position})
    for (CkmeFrame frame : {CkmeFrame::EgoRelativeX, CkmeFrame::Absolute}) {
      const auto ckme = test::fixtureCkme(8, output, frame);
      struct Setting {
        const char* planner;
        DrSupport support;
        DrCentre centre;
        DrFormulation formulation;
      };
      for (const Setting& set :
           {Setting{"cmpc", DrSupport::Reachable, DrCentre::Distribution, DrFormulation::Condensed},
            Setting{"drcmpc", DrSupport::Reachable, DrCentre::Distribution,
                    DrFormulation::Condensed},
            Setting{"drcmpc", DrSupport::Samples, DrCentre::Distribution, DrFormulation::Condensed},
            Setting{"drcmpc", DrSupport::Samples, DrCentre::Embedding, DrFormulation::Condensed},
            Setting{"drcmpc", DrSupport::Samples, DrCentre::Distribution, DrFormulation::Lifted}}) {
        PlannerConfig c = config;
        c.dr_support = set.support;
        c.dr_centre = set.centre;
        c.dr_formulation = set.formulation;
        PlannerSuite suite(c, ckme);
        PlanRequest req = test::scenarioOneRequest(set.planner);
        req.ego = State(6.0, 0.9, 0.0, 10.0);  // beside the obstacle: the constraint matters
        const PlanResponse r = solve(suite, req);
        ++tried;
        SCOPED_TRACE(std::string(toString(output)) + " " + toString(frame) + " " + set.planner +
                     " " + toString(set.support) + " " + toString(set.centre) + " " +
                     toString(set.formulation));
        ASSERT_NE(r.status, PlanStatus::Invalid) << r.message;
        if (r.status != PlanStatus::Solved) {
          std::cout << "not solved (" << toString(r.status) << "): " << toString(output) << " "
                    << toString(frame) << " " << set.planner << " " << toString(set.support) << " "
                    << toString(set.centre) << " " << toString(set.formulation) << "\n";
          continue;
        }
        ++checked;
        const OracleVerdict v = checkSolvedPlan(&ckme->model(), req, oracleConfig(c), r);
        EXPECT_TRUE(v.ok) << v.why;
      }
    }
  EXPECT_GE(checked, tried / 2) << "too few solved plans to check";
}

// The model as a file: the oracle reads it with the model file reader and reaches the same verdict.
TEST_F(OraclePlans, ReadsTheModelFile) {
  const std::string path =
      ::testing::TempDir() + "oracle_model_" + std::to_string(::getpid()) + ".json";
  saveModelFile(model()->model(), path);
  PlannerSuite suite(config, model());
  PlanRequest req = test::scenarioOneRequest("drcmpc");
  const PlanResponse r = solve(suite, req);
  ASSERT_EQ(r.status, PlanStatus::Solved) << r.message;
  const OracleVerdict v = checkSolvedPlan(path, req, view, r);
  EXPECT_TRUE(v.ok) << v.why;
  ASSERT_EQ(v.dr.size(), 8u);
  const OracleVerdict same = inspectPlan(&model()->model(), req, view, r);
  for (size_t k = 0; k < v.dr.size(); ++k) EXPECT_NEAR(v.dr[k].primal, same.dr[k].primal, 1e-9);
  std::remove(path.c_str());
}

// A softened plan (the obstacle on the ego: no plan keeps d_safe at step 1) passes with its slack
// and fails without it, for every planner: the oracle holds solved_soft to its own promise.
TEST_F(OraclePlans, ASoftenedPlanPassesWithinItsSlackOnly) {
  PlannerSuite suite(config, model());
  for (const char* planner : {"nmpc", "cmpc", "drcmpc"}) {
    SCOPED_TRACE(planner);
    const CkmeModel* m = std::string(planner) == "nmpc" ? nullptr : &model()->model();
    PlanRequest req = test::scenarioOneRequest(planner);
    req.obstacles[0].state = req.ego;
    const PlanResponse r = solve(suite, req);
    ASSERT_EQ(r.status, PlanStatus::SolvedSoft) << r.message;
    ASSERT_GT(r.max_slack, 1e-3);
    const OracleVerdict v = checkSolvedPlan(m, req, view, r);
    EXPECT_TRUE(v.ok) << v.why;
    PlanResponse tight = r;
    tight.max_slack = 0.0;
    const OracleVerdict vt = inspectPlan(m, req, view, tight);
    EXPECT_FALSE(vt.ok) << "a softened plan passed with its slack set to 0";
    EXPECT_NE(vt.why.find("safe"), std::string::npos) << vt.why;
    if (std::string(planner) != "drcmpc") {
      // A point row's slack is exactly what it lacks of d_safe: half of it is too little (so the
      // slack is measured, not taken as leave to skip the check). The DR allowance, slack / alpha,
      // is looser than a condensed row needs, so halving it does not bite there.
      PlanResponse half = r;
      half.max_slack *= 0.5;
      EXPECT_FALSE(inspectPlan(m, req, view, half).ok)
          << "a softened plan passed on half its slack";
    }
    PlanResponse claimed = r;
    claimed.status = PlanStatus::Solved;
    EXPECT_FALSE(inspectPlan(m, req, view, claimed).ok) << "a softened plan passed as solved";
  }
}

TEST_F(OraclePlans, ABrokenPlanFails) {
  PlannerSuite suite(config, model());
  PlanRequest nmpc = test::scenarioOneRequest("nmpc");
  const PlanResponse rn = solve(suite, nmpc);
  PlanRequest dr = test::scenarioOneRequest("drcmpc");
  const PlanResponse rd = solve(suite, dr);
  PlanRequest cmpc = test::scenarioOneRequest("cmpc");
  const PlanResponse rc = solve(suite, cmpc);
  ASSERT_EQ(rn.status, PlanStatus::Solved);
  ASSERT_EQ(rd.status, PlanStatus::Solved);
  ASSERT_EQ(rc.status, PlanStatus::Solved);
  const CkmeModel& m = model()->model();
  ASSERT_TRUE(inspectPlan(nullptr, nmpc, view, rn).ok);
  ASSERT_TRUE(inspectPlan(&m, dr, view, rd).ok);
  ASSERT_TRUE(inspectPlan(&m, cmpc, view, rc).ok);
  auto expectFails = [&](const CkmeModel* model, const PlanRequest& req, const PlanResponse& r,
                         const std::string& what) {
    const OracleVerdict v = inspectPlan(model, req, view, r);
    EXPECT_FALSE(v.ok) << "a plan with " << what << " passed";
    return v.why;
  };
  {  // one state moved by 1 cm
    PlanResponse r = rn;
    r.states[3][1] += 0.01;
    EXPECT_NE(expectFails(nullptr, nmpc, r, "a moved state").find("dynamics"), std::string::npos);
  }
  {  // a control out of bounds, the states re-simulated so that only the bound is broken
    PlanResponse r = rn;
    r.controls[2][0] = 4.5;
    r.states = resimulate(nmpc.ego, r.controls, 0.1, 2.5);
    EXPECT_NE(expectFails(nullptr, nmpc, r, "u(2).a = 4.5").find("bounds: u(2).a"),
              std::string::npos);
  }
  {  // a speed above its bound
    PlanResponse r = rn;
    for (auto& u : r.controls) u[0] = 4.0;
    PlanRequest fast = nmpc;
    fast.ego[3] = 14.0;
    r.states = resimulate(fast.ego, r.controls, 0.1, 2.5);
    EXPECT_NE(expectFails(nullptr, fast, r, "v > 15").find("bounds: x("), std::string::npos);
  }
  {  // a DR bound lowered below what a distribution in the ball attains
    PlanResponse r = rd;
    const OracleVerdict ok = inspectPlan(&m, dr, view, rd);
    size_t worst = 0;
    for (size_t k = 0; k < ok.dr.size(); ++k)
      if (ok.dr[k].primal > ok.dr[worst].primal) worst = k;
    r.risk[0][static_cast<size_t>(ok.dr[worst].step - 1)] = ok.dr[worst].primal - 1e-3;
    EXPECT_NE(expectFails(&m, dr, r, "a lowered bound").find("does not bound"), std::string::npos);
  }
  {  // a DR plan checked against a larger safety distance than it was planned for
    PlanRequest wider = dr;
    wider.d_safe = 10.0;
    PlanResponse r = rd;
    // The reported bounds are the planner's at d_safe 0.5, so they no longer bound either.
    EXPECT_NE(expectFails(&m, wider, r, "a d_safe it was not planned for").find("does not bound"),
              std::string::npos);
    // Every loss, and so every CVaR, moves by 10 - 0.5: with the bounds moved alike they are
    // right again, and the safety promise itself fails.
    for (auto& row : r.risk)
      for (double& b : row) b += 9.5;
    EXPECT_NE(expectFails(&m, wider, r, "d_safe 10 and moved bounds").find("not safe"),
              std::string::npos);
  }
  {  // a DR bound raised: it still bounds, but is not the worst case it claims to be
    PlanResponse r = rd;
    r.risk[0][6] += 1e-3;
    EXPECT_NE(expectFails(&m, dr, r, "a raised bound").find("looser than its definition"),
              std::string::npos);
  }
  {  // CMPC: a reported prediction moved; then a plan unsafe against the oracle's own prediction
    PlanResponse r = rc;
    r.obstacles[0].predicted[4][0] += 0.01;
    EXPECT_NE(expectFails(&m, cmpc, r, "a moved prediction").find("prediction"), std::string::npos);
    PlanRequest wider = cmpc;
    wider.d_safe = 10.0;
    EXPECT_NE(expectFails(&m, wider, rc, "d_safe 10").find("below d_safe"), std::string::npos);
  }
  {  // the reachable support's cells moved outside the box
    PlanResponse r = rd;
    for (auto& cell : r.obstacles[0].support[5].cells) cell[1] += 1.0;
    EXPECT_FALSE(inspectPlan(&m, dr, view, r).ok);
  }
  {  // not solved
    PlanResponse r = rn;
    r.status = PlanStatus::Fallback;
    EXPECT_FALSE(inspectPlan(nullptr, nmpc, view, r).ok);
  }
}

}  // namespace
}  // namespace drcmpc::oracle
