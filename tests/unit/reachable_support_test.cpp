// The reachable support (docs/robustness.md): the reachable boxes hold every state the limits
// and the simulator allow; the certificate on samples plus support points is the worst CVaR
// over that finite support (against a brute-force search over distributions), conservative for
// the cells' continuum with the margin, non-decreasing in epsilon; and a plan at a large radius
// keeps sqrt(d_safe) from the reachable set.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/planner/planner.h"
#include "core/predict/rbf_kernel.h"
#include "core/predict/reachable_set.h"
#include "core/risk/certified_bound.h"
#include "core/risk/embedding_features.h"
#include "core/risk/reachable_support.h"
#include "core/sim/scenario.h"
#include "core/sim/simulator.h"
#include "io/scenario_json.h"
#include "oracle_gtest.h"
#include "test_fixtures.h"

namespace drcmpc::test {
namespace {

double distanceToBox(const Eigen::Vector2d& p, const PositionBox& b) {
  return (p - b.nearest(p)).norm();
}

// One Euler step of the bicycle, clipped to the limits' state box as the simulator clips its
// obstacles (core/sim/simulator.cpp).
State limitedStep(const State& x, double a, double delta, const ObstacleLimits& lim, double dt) {
  BicycleModel m;
  m.dt = dt;
  m.wheelbase = lim.wheelbase;
  State n = m.step(x, Control(a, delta));
  n[kPy] = std::clamp(n[kPy], lim.y_min, lim.y_max);
  n[kTheta] = std::clamp(n[kTheta], lim.theta_min, lim.theta_max);
  n[kV] = std::clamp(n[kV], lim.v_min, lim.v_max);
  return n;
}

TEST(ReachableSet, HoldsEveryTrajectoryWithinTheLimits) {
  const ObstacleLimits lim;
  const double dt = 0.1;
  const int N = 8;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const State x0(20 * u01(rng), lim.y_max * u01(rng), 0.3 * u01(rng), lim.v_max * u01(rng));
    const std::vector<PositionBox> boxes = reachableBoxes(x0, lim, dt, N);
    ASSERT_EQ(boxes.size(), static_cast<size_t>(N));
    // Bang-bang and random controls: the extremes are where an outer approximation fails first.
    for (int path = 0; path < 20; ++path) {
      State x = x0;
      for (int i = 1; i <= N; ++i) {
        const double a = path % 4 == 0   ? lim.a_max
                         : path % 4 == 1 ? lim.a_min
                                         : lim.a_min + (lim.a_max - lim.a_min) * u01(rng);
        const double d = path % 3 == 0 ? lim.steer_max : (2 * u01(rng) - 1) * lim.steer_max;
        x = limitedStep(x, a, d, lim, dt);
        ASSERT_TRUE(boxes[static_cast<size_t>(i - 1)].contains(x.head<2>(), 1e-9))
            << "trial " << trial << " path " << path << " step " << i << ": (" << x[kPx] << ", "
            << x[kPy] << ") outside [" << boxes[i - 1].lo.transpose() << "] - ["
            << boxes[i - 1].hi.transpose() << "]";
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 400 * 20 * N);
}

TEST(ReachableSet, StepOneIsTheEulerStepAndBoxesGrow) {
  const ObstacleLimits lim;
  const State x0(10.0, 0.5, 0.0, 1.0);
  const std::vector<PositionBox> b = reachableBoxes(x0, lim, 0.1, 8);
  // x(1)'s position follows from x(0) alone.
  EXPECT_NEAR(b[0].lo[0], 10.1, 1e-12);
  EXPECT_NEAR(b[0].hi[0], 10.1, 1e-12);
  EXPECT_NEAR(b[0].hi[1] - b[0].lo[1], 0.0, 1e-12);
  for (size_t i = 1; i < b.size(); ++i) {
    EXPECT_GE(b[i].hi[0] - b[i].lo[0], b[i - 1].hi[0] - b[i - 1].lo[0]);
    EXPECT_GE(b[i].hi[1], b[i - 1].hi[1]);
  }
}

TEST(ReachableSet, RejectsInvalidLimits) {
  ObstacleLimits lim;
  lim.a_min = 1.0;
  EXPECT_NE(lim.validate().find("a_min"), std::string::npos);
  EXPECT_THROW(reachableBoxes(State(0, 0, 0, 1), lim, 0.1, 8), std::invalid_argument);
  EXPECT_THROW(reachableBoxes(State(0, 0, 0, 1), ObstacleLimits{}, 0.0, 8), std::invalid_argument);
  EXPECT_THROW(reachableBoxes(State(NAN, 0, 0, 1), ObstacleLimits{}, 0.1, 8),
               std::invalid_argument);
}

// The simulator's obstacles, in closed loop with an NMPC ego (no model needed), every behaviour:
// from each observed state, the next N positions lie in the boxes. This checks the defaults
// against the adversarial rule (twice the ego's velocity change) and the obstacles' MPCs.
TEST(ReachableSet, HoldsTheSimulatorsObstacles) {
  const PlannerConfig config = testConfig();
  const ObstacleLimits lim;
  Simulator sim(config, nullptr);
  int checked = 0;
  for (const char* file : {"scenario1.json", "scenario2.json"})
    for (ObstacleBehavior b : {ObstacleBehavior::Neutral, ObstacleBehavior::Cooperative,
                               ObstacleBehavior::Adversarial}) {
      const Scenario s =
          loadScenarioFile(std::string(DRCMPC_SOURCE_DIR) + "/config/scenarios/" + file);
      EgoPolicy ego;
      ego.planner = PlannerKind::Nmpc;
      SimulationOptions opt;
      opt.steps = 40;
      opt.behavior = b;
      const Episode e = sim.run(s, ego, opt);
      const int N = config.horizon;
      for (size_t o = 1; o < e.agent_ids.size(); ++o)
        for (size_t t = 0; t + 1 < e.steps.size(); ++t) {
          const std::vector<PositionBox> boxes =
              reachableBoxes(e.steps[t].states[o], lim, config.model.dt, N);
          for (int i = 1; i <= N && t + i < e.steps.size(); ++i) {
            const Eigen::Vector2d p = e.steps[t + i].states[o].head<2>();
            ASSERT_TRUE(boxes[static_cast<size_t>(i - 1)].contains(p, 1e-6))
                << file << " " << toString(b) << " obstacle " << o << " t " << t << " i " << i;
            ++checked;
          }
        }
    }
  EXPECT_GT(checked, 1000);
}

TEST(SupportCells, TileTheWindowOfTheReachableBox) {
  const PositionBox box{{10.0, 0.2}, {13.0, 1.1}};
  SupportGridOptions opt;
  opt.spacing = 0.25;
  opt.window = 0.5;
  const Eigen::Vector2d ego(9.0, 1.6);
  const std::vector<SupportCell> cells = supportCells(box, ego, opt);
  // The window around the nearest point (10, 1.1) is [9.5, 10.5] x [0.6, 1.6], cut by the box to
  // [10, 10.5] x [0.6, 1.1]: 2 x 2 cells of 0.25.
  ASSERT_EQ(cells.size(), 4u);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(10.0, 10.5), uy(0.6, 1.1);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2d q(ux(rng), uy(rng));
    bool in = false;
    for (const SupportCell& c : cells) {
      ASSERT_LE(c.half.maxCoeff(), 0.5 * opt.spacing + 1e-12);
      in = in || ((q - c.centre).cwiseAbs().array() <= c.half.array() + 1e-12).all();
    }
    ASSERT_TRUE(in) << q.transpose();
  }
  // A box far from the ego still gets cells, around its point nearest to the ego.
  EXPECT_TRUE(supportCells(PositionBox{{20, 0}, {21, 1}}, Eigen::Vector2d(9, 0.5), opt).size() > 0);
  opt.spacing = 0.0;
  EXPECT_THROW(supportCells(box, ego, opt), std::invalid_argument);
}

TEST(SupportCells, CellLossIsTheLargestLossOverTheCellWithItsDerivatives) {
  const SupportCell cell{{1.0, 0.5}, {0.2, 0.1}};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector2d p(1.0 + u(rng), 0.5 + u(rng));
    Eigen::Vector2d g, h;
    const double c = cellLoss(p, cell, 0.5, &g, &h);
    // The largest loss over the cell, by brute force on a fine grid of the cell.
    double best = -1e9;
    for (int a = 0; a <= 40; ++a)
      for (int b = 0; b <= 40; ++b) {
        const Eigen::Vector2d q = cell.centre - cell.half +
                                  Eigen::Vector2d(cell.half[0] * a / 20.0, cell.half[1] * b / 20.0);
        best = std::max(best, 0.5 - (p - q).squaredNorm());
      }
    // Never below the loss at any point of the cell (conservative), and the grid's spacing
    // (a 40th of the cell) is all that separates it from the largest.
    EXPECT_GE(c, best - 1e-12) << p.transpose();
    EXPECT_LE(c - best, 1e-4) << p.transpose();
    // Gradient and Hessian against central differences (away from the kinks).
    const double hstep = 1e-6;
    for (int d = 0; d < 2; ++d) {
      if (std::abs(std::abs(p[d] - cell.centre[d]) - cell.half[d]) < 1e-4) continue;
      Eigen::Vector2d e = Eigen::Vector2d::Zero();
      e[d] = hstep;
      Eigen::Vector2d gp, gm;
      const double fd =
          (cellLoss(p + e, cell, 0.5, &gp) - cellLoss(p - e, cell, 0.5, &gm)) / (2 * hstep);
      EXPECT_NEAR(g[d], fd, 1e-6);
      EXPECT_NEAR(h[d], (gp[d] - gm[d]) / (2 * hstep), 1e-5);
    }
  }
}

// A small support: three samples with nominal weights and two support points without.
struct SmallSupport {
  Eigen::MatrixXd points;  // 5 x 2
  Eigen::VectorXd beta;    // 5
  Eigen::MatrixXd K, phi;
  double length = 0.6;
};

SmallSupport smallSupport() {
  SmallSupport s;
  s.points.resize(5, 2);
  s.points << 0.0, 0.0, 0.3, 0.1, -0.2, 0.25,  // samples
      0.9, 0.0, 0.6, 0.5;                      // support points
  s.beta.resize(5);
  s.beta << 0.5, 0.3, 0.2, 0.0, 0.0;
  s.K = RbfKernel(s.length).gram(s.points);
  EmbeddingFeatureOptions full;
  full.rel_tol = 0.0;
  full.max_rank = 5;
  s.phi = embeddingFeatures(s.K, full);
  return s;
}

// CVaR_alpha of losses c under weights q (q >= 0, sum 1): the mean of the upper alpha tail.
double cvar(const Eigen::VectorXd& c, const Eigen::VectorXd& q, double alpha) {
  std::vector<int> order(static_cast<size_t>(c.size()));
  for (int k = 0; k < c.size(); ++k) order[static_cast<size_t>(k)] = k;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return c[a] > c[b]; });
  double left = alpha, sum = 0;
  for (int k : order) {
    const double take = std::min(left, q[k]);
    sum += take * c[k];
    left -= take;
    if (left <= 0) break;
  }
  return sum / alpha;
}

// The largest CVaR over distributions on a grid of the simplex (masses in steps of 1/n) inside
// the MMD ball: a lower bound of the worst case that a fine grid makes tight.
double bruteForceWorstCvar(const SmallSupport& s, const Eigen::VectorXd& c, double eps,
                           double alpha, int n) {
  double best = -1e300;
  Eigen::VectorXd q(5);
  for (int a = 0; a <= n; ++a)
    for (int b = 0; a + b <= n; ++b)
      for (int d = 0; a + b + d <= n; ++d)
        for (int e = 0; a + b + d + e <= n; ++e) {
          q << a, b, d, e, n - a - b - d - e;
          q /= n;
          const Eigen::VectorXd diff = q - s.beta;
          if (diff.dot(s.K * diff) > eps * eps) continue;
          best = std::max(best, cvar(c, q, alpha));
        }
  return best;
}

TEST(SupportCertificate, IsTheWorstCvarOverTheFiniteSupport) {
  const SmallSupport s = smallSupport();
  const double alpha = 0.2;
  CertifiedBoundSolver solver;
  CertifiedBoundResult res;
  for (const Eigen::Vector2d& ego : {Eigen::Vector2d(1.2, 0.1), Eigen::Vector2d(0.8, 0.7)})
    for (double eps : {0.05, 0.15, 0.3, 0.6}) {
      CertifiedBoundInput in;
      in.c =
          (0.5 - (s.points.rowwise() - ego.transpose()).rowwise().squaredNorm().array()).matrix();
      in.beta = s.beta;
      in.phi = s.phi;
      in.epsilon = eps;
      in.alpha = alpha;
      solver.solve(in, 1e-9, res);
      ASSERT_TRUE(res.bounded);
      const double brute = bruteForceWorstCvar(s, in.c, eps, alpha, 40);
      // Weak duality: no distribution in the ball exceeds the certificate; strong duality and a
      // fine grid: the certificate is not loose either (the grid's granularity costs a little).
      EXPECT_LE(brute, res.bound + 1e-7) << "eps " << eps;
      EXPECT_GE(brute, res.bound - 0.03 * (in.c.maxCoeff() - in.c.minCoeff())) << "eps " << eps;
      // Without the support points the worst case is lower: they are what the ball gains.
      CertifiedBoundInput samples = in;
      samples.c = in.c.head(3);
      samples.beta = in.beta.head(3);
      samples.phi = embeddingFeatures(s.K.topLeftCorner(3, 3), {0.0, 3});
      CertifiedBoundResult rs;
      solver.solve(samples, 1e-9, rs);
      EXPECT_LE(rs.bound, res.bound + 1e-7);
    }
}

TEST(SupportCertificate, MarginCoversTheCellsContinuum) {
  // Distributions on points inside the cells (a fine sub-grid) at radius eps have CVaR at most
  // the certificate over the cells' centres with the cells' largest losses at eps + kappa.
  SmallSupport s = smallSupport();
  const double alpha = 0.2, d_safe = 0.5;
  const std::vector<SupportCell> cells = {{{0.9, 0.0}, {0.1, 0.1}}, {{0.6, 0.5}, {0.1, 0.1}}};
  const double kappa = discretisationMargin(cells[0].half.norm(), s.length);
  EXPECT_NEAR(kappa, std::sqrt(2 - 2 * std::exp(-0.02 / (2 * 0.36))), 1e-12);
  CertifiedBoundSolver solver;
  CertifiedBoundResult res;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector2d ego(1.1, 0.35);
  for (double eps : {0.1, 0.3}) {
    CertifiedBoundInput in;
    in.c.resize(5);
    for (int j = 0; j < 3; ++j)
      in.c[j] = d_safe - (s.points.row(j).transpose() - ego).squaredNorm();
    for (int k = 0; k < 2; ++k) in.c[3 + k] = cellLoss(ego, cells[static_cast<size_t>(k)], d_safe);
    in.beta = s.beta;
    in.phi = s.phi;
    in.epsilon = eps + kappa;
    in.alpha = alpha;
    solver.solve(in, 1e-9, res);
    ASSERT_TRUE(res.bounded);
    // Random distributions: the samples' mass moved partly onto random points of the cells.
    int inside = 0;
    for (int trial = 0; trial < 4000; ++trial) {
      Eigen::MatrixXd pts(3 + 2, 2);
      pts.topRows(3) = s.points.topRows(3);
      for (int k = 0; k < 2; ++k)
        pts.row(3 + k) =
            (cells[static_cast<size_t>(k)].centre +
             cells[static_cast<size_t>(k)].half.cwiseProduct(Eigen::Vector2d(u(rng), u(rng))))
                .transpose();
      Eigen::VectorXd q = s.beta;
      const double m1 = 0.3 * std::abs(u(rng)), m2 = 0.3 * std::abs(u(rng));
      q.head(3) *= (1.0 - m1 - m2);
      q[3] = m1;
      q[4] = m2;
      // MMD to the nominal embedding in the true kernel over these points.
      Eigen::MatrixXd all(8, 2);
      all.topRows(5) = pts;
      all.bottomRows(3) = s.points.topRows(3);
      const Eigen::MatrixXd K = RbfKernel(s.length).gram(all);
      Eigen::VectorXd diff(8);
      diff.head(5) = q;
      diff.tail(3) = -s.beta.head(3);
      if (diff.dot(K * diff) > eps * eps) continue;
      ++inside;
      Eigen::VectorXd c(5);
      for (int j = 0; j < 5; ++j) c[j] = d_safe - (pts.row(j).transpose() - ego).squaredNorm();
      ASSERT_LE(cvar(c, q, alpha), res.bound + 1e-7) << "eps " << eps << " trial " << trial;
    }
    EXPECT_GT(inside, 100);
  }
}

TEST(SupportCertificate, BoundIsNonDecreasingInEpsilon) {
  const SmallSupport s = smallSupport();
  CertifiedBoundSolver solver;
  CertifiedBoundResult res;
  CertifiedBoundInput in;
  in.c = (0.5 - (s.points.rowwise() - Eigen::RowVector2d(1.0, 0.3)).rowwise().squaredNorm().array())
             .matrix();
  in.beta = s.beta;
  in.phi = s.phi;
  in.alpha = 0.1;
  double last = -1e300;
  for (double eps = 0.02; eps <= 1.5; eps *= 1.3) {
    in.epsilon = eps;
    solver.solve(in, 1e-10, res);
    ASSERT_TRUE(res.bounded);
    EXPECT_GE(res.bound, last - 1e-8) << "eps " << eps;
    last = res.bound;
  }
  // A large radius reaches the worst support point's loss (every distribution on the support).
  EXPECT_NEAR(last, in.c.maxCoeff(), 1e-6);
}

// The Scenario I snapshot with the ego beside the obstacle: on the reachable support the planned
// distance to the reachable set grows with epsilon, and at a large radius it is sqrt(d_safe).
TEST(ReachablePlanner, DistanceToTheReachableSetGrowsWithEpsilon) {
  PlannerConfig c = testConfig();
  c.dr_support = DrSupport::Reachable;
  const auto ckme = fixtureCkme();
  PlannerSuite suite(c, ckme);
  PlanRequest req = scenarioOneRequest("drcmpc");
  req.ego = State(6.0, 0.9, 0.0, 10.0);
  req.report_support = true;  // the oracle checks the cells the certificate used
  const std::vector<PositionBox> boxes =
      reachableBoxes(req.obstacles[0].state, c.obstacleLimits(""), c.model.dt, c.horizon);
  double last = 0.0;
  for (double eps : {0.05, 0.1, 0.2, 0.8}) {
    req.epsilon = eps;
    suite.resetWarmStart();
    const PlanResponse r = suite.plan(req);
    ASSERT_EQ(r.status, PlanStatus::Solved) << r.message;
    EXPECT_EQ(r.dr_support, "reachable");
    ASSERT_EQ(r.risk.size(), 1u);
    for (double b : r.risk[0]) EXPECT_LE(b, 1e-6);
    // The same promise recomputed by the independent oracle (tests/oracle).
    const oracle::OracleVerdict v =
        oracle::expectOracleAccepts(&ckme->model(), req, c, r, ", eps " + std::to_string(eps));
    for (const oracle::DrStepCheck& s : v.dr) EXPECT_TRUE(s.cells_checked) << "step " << s.step;
    double d = 1e9;
    for (int i = 1; i <= c.horizon; ++i)
      d = std::min(d, distanceToBox(r.states[static_cast<size_t>(i)].head<2>(), boxes[i - 1]));
    EXPECT_GE(d, last - 2e-3) << "eps " << eps;
    last = d;
  }
  // The smoothing gap (1e-3 m^2) is the only slack: sqrt(0.5 - 1e-3) - tolerance.
  EXPECT_GE(last, std::sqrt(c.d_safe - 2e-3));
}

TEST(ReachablePlanner, NeedsTheCondensedFormulation) {
  PlannerConfig c = testConfig();
  c.dr_support = DrSupport::Reachable;
  c.dr_formulation = DrFormulation::Lifted;
  EXPECT_THROW(PlannerSuite(c, fixtureCkme()).plan(scenarioOneRequest("drcmpc")),
               std::invalid_argument);
}

}  // namespace
}  // namespace drcmpc::test
