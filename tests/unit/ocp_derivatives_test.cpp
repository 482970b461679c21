// Every cost and constraint set of the OCP against finite differences, at random points around
// a Scenario I trajectory, for each predictor, output form and the soft variants.
#include <gtest/gtest.h>

#include "core/ocp/certificate_regularization.h"
#include "core/ocp/dynamics_constraint.h"
#include "core/ocp/safety_constraint.h"
#include "core/ocp/tracking_cost.h"
#include "core/risk/dr_condensed_constraint.h"
#include "core/risk/dr_cvar_constraint.h"
#include "core/risk/reachable_support.h"
#include "core/risk/simplex_distance.h"
#include "derivative_check.h"
#include "test_fixtures.h"

namespace drcmpc::test {
namespace {

// A random point near a plausible plan: positions along the lane, small heading and steering.
Eigen::VectorXd randomPoint(const OcpLayout& L, unsigned seed) {
  std::srand(seed);
  Eigen::VectorXd x = Eigen::VectorXd::Random(L.size());
  for (int k = 0; k < L.horizon; ++k) {
    x[L.u(k, kAccel)] *= 3.0;
    x[L.u(k, kSteer)] *= 0.4;
    x[L.x(k + 1, kPx)] = 1.0 * (k + 1) + 0.3 * x[L.x(k + 1, kPx)];
    x[L.x(k + 1, kPy)] = 0.8 + 0.4 * x[L.x(k + 1, kPy)];
    x[L.x(k + 1, kTheta)] *= 0.3;
    x[L.x(k + 1, kV)] = 9.0 + x[L.x(k + 1, kV)];
  }
  if (L.soft)
    for (int o = 0; o < L.obstacles; ++o)
      for (int i = 1; i <= L.horizon; ++i) x[L.slack(o, i)] = std::abs(x[L.slack(o, i)]);
  return x;
}

// As the planner does: each step's radius reaches a distribution at the plan x (the CKME
// weights have either sign), with 0.1 of margin for the finite differences' steps.
Eigen::VectorXd radiiReachingDistributions(const OcpLayout& L, const Eigen::VectorXd& x,
                                           const CkmePredictor& pred, const FittedCkme& model) {
  Eigen::VectorXd eps(L.horizon), plan, z;
  for (int i = 1; i <= L.horizon; ++i) {
    stackPlan(L, x, i - 1, plan);
    pred.context(i, plan, z);
    const Eigen::VectorXd beta = model.sampleWeights(model.step(i).beta(z));
    eps[i - 1] = 0.1 + mmdDistanceToSimplex(model.dr(i).phi, beta).distance;
  }
  return eps;
}

TEST(OcpDerivatives, TrackingCostAndDynamics) {
  for (bool soft : {false, true}) {
    OcpLayout L(8, 1, {}, soft);
    Nlp nlp(L.size());
    CostWeights w;
    w.R1 = {0.3, 0.2};
    w.Q_stage = {0.1, 0.2, 0.3, 0.4};
    auto* cost = nlp.addCost(std::make_unique<TrackingCost>(L, w));
    cost->setParameters({0.5, -0.1}, {1.0, 0.5, 0.0, 15.0});
    if (soft) nlp.addCost(std::make_unique<L1PenaltyCost>(L, 10.0));
    auto* dyn = nlp.addConstraintSet(std::make_unique<DynamicsConstraint>(L, BicycleModel{}));
    dyn->setInitialState({0.0, 0.5, 0.1, 10.0});
    nlp.finalize();
    for (unsigned seed : {1u, 2u, 3u})
      checkNlpDerivatives(nlp, randomPoint(L, seed), seed, soft ? "soft dynamics" : "dynamics");
  }
}

TEST(OcpDerivatives, SafetyConstantVelocity) {
  OcpLayout L(8, 2, {}, true);
  Nlp nlp(L.size());
  ConstantVelocityPredictor p0(0.1), p1(0.1);
  p0.prepare(State(0, 0.5, 0, 10), State(10, 0.5, 0, 1));
  p1.prepare(State(0, 0.5, 0, 10), State(20, 1.5, 0.1, 2));
  nlp.addConstraintSet(std::make_unique<SafetyConstraint>(L, 0, p0));
  nlp.addConstraintSet(std::make_unique<SafetyConstraint>(L, 1, p1));
  nlp.finalize();
  for (unsigned seed : {4u, 5u})
    checkNlpDerivatives(nlp, randomPoint(L, seed), seed, "nmpc safety");
}

TEST(OcpDerivatives, SafetyCkmeEveryOutputAndFrame) {
  for (CkmeOutput out : {CkmeOutput::ResidualCv, CkmeOutput::Position})
    for (CkmeFrame fr : {CkmeFrame::EgoRelativeX, CkmeFrame::Absolute}) {
      auto model = fixtureCkme(8, out, fr);
      CkmePredictor pred(model);
      // Obstacle close to the plan so that the kernels are far from zero.
      pred.prepare(State(0, 0.5, 0, 10), State(6, 0.7, 0.05, 1));
      OcpLayout L(8, 1, {}, false);
      Nlp nlp(L.size());
      nlp.addConstraintSet(std::make_unique<SafetyConstraint>(L, 0, pred));
      nlp.finalize();
      for (unsigned seed : {6u, 7u})
        checkNlpDerivatives(nlp, randomPoint(L, seed), seed,
                            std::string("cmpc safety ") + toString(out) + " " + toString(fr));
    }
}

TEST(OcpDerivatives, DrCvarSetsAtRandomPoints) {
  // Both centres of the ball (core/risk/ball_centre.h): the distribution's maps change with the
  // plan (the projection's active set), the embedding's are constant.
  for (DrCentre centre : {DrCentre::Distribution, DrCentre::Embedding})
    for (CkmeOutput out : {CkmeOutput::ResidualCv, CkmeOutput::Position})
      for (bool soft : {false, true}) {
        auto model = fixtureCkme(8, out);
        CkmePredictor pred(model);
        pred.prepare(State(0, 0.5, 0, 10), State(6, 0.7, 0.05, 1));
        std::vector<int> ranks;
        for (int i = 1; i <= 8; ++i) ranks.push_back(static_cast<int>(model->dr(i).phi.cols()));
        OcpLayout L(8, 1, ranks, soft);
        Nlp nlp(L.size());
        nlp.addCost(std::make_unique<CertificateRegularization>(L, 0.3));
        auto* dr = nlp.addConstraintSet(std::make_unique<DrCvarConstraint>(L, 0, pred));
        dr->setParameters(0.5, 0.1, Eigen::VectorXd::LinSpaced(8, 0.05, 0.4));
        dr->setCentre(centre);
        nlp.finalize();
        for (unsigned seed : {8u, 9u, 10u})
          checkNlpDerivatives(nlp, randomPoint(L, seed), seed,
                              std::string("dr-cvar ") + toString(centre) + " " + toString(out) +
                                  (soft ? " soft" : ""));
      }
}

TEST(OcpDerivatives, DrCondensedSetsAtRandomPoints) {
  // The condensed rows evaluate an inner solve per step; their derivatives come from its implicit
  // differentiation composed with c(p(i)) and b(z_i). Each smoothing level, both output forms,
  // hard and soft, and a far obstacle (all samples safe) as well as a near one.
  for (DrCentre centre : {DrCentre::Distribution, DrCentre::Embedding})
    for (CkmeOutput out : {CkmeOutput::ResidualCv, CkmeOutput::Position})
      for (bool soft : {false, true})
        for (double obstacle_x : {3.0, 6.0}) {
          auto model = fixtureCkme(8, out);
          CkmePredictor pred(model);
          pred.prepare(State(0, 0.5, 0, 10), State(obstacle_x, 0.7, 0.05, 1));
          OcpLayout L(8, 1, {}, soft);
          Nlp nlp(L.size());
          auto* dr = nlp.addConstraintSet(std::make_unique<DrCondensedConstraint>(L, 0, pred));
          dr->setCentre(centre);
          nlp.finalize();
          for (double gap : {1e-2, 1e-3}) {
            for (unsigned seed : {8u, 9u}) {
              const Eigen::VectorXd x = randomPoint(L, seed);
              dr->setParameters(0.5, 0.1, radiiReachingDistributions(L, x, pred, *model), gap);
              Eigen::VectorXd g(nlp.constraints());
              nlp.constraintValues(x, g);
              ASSERT_TRUE(g.allFinite());
              checkNlpDerivatives(nlp, x, seed,
                                  std::string("dr-condensed ") + toString(centre) + " " +
                                      toString(out) + (soft ? " soft" : "") + " obstacle x " +
                                      std::to_string(obstacle_x) + " gap " + std::to_string(gap));
            }
          }
        }
}

TEST(OcpDerivatives, DrCondensedOnTheReachableSupport) {
  // The rows with support points beyond the samples (core/risk/reachable_support.h): the cells'
  // largest losses (C^1, piecewise-constant Hessian) or the centres' losses, and the features
  // over samples and cells. The obstacle is near the plan so that the cells matter.
  for (DrCentre centre : {DrCentre::Distribution, DrCentre::Embedding})
    for (bool cell_losses : {true, false}) {
      auto model = fixtureCkme(8);
      CkmePredictor pred(model);
      const State obstacle(6, 0.7, 0.05, 1);
      pred.prepare(State(0, 0.5, 0, 10), obstacle);
      OcpLayout L(8, 1, {}, false);
      Nlp nlp(L.size());
      auto* dr = nlp.addConstraintSet(std::make_unique<DrCondensedConstraint>(L, 0, pred));
      dr->setCentre(centre);
      nlp.finalize();
      for (unsigned seed : {8u, 9u, 12u}) {
        const Eigen::VectorXd x = randomPoint(L, seed);
        SupportGridOptions grid;
        grid.cell_losses = cell_losses;
        const std::vector<PositionBox> boxes = reachableBoxes(obstacle, ObstacleLimits{}, 0.1, 8);
        std::vector<std::vector<SupportCell>> cells;
        for (int i = 1; i <= 8; ++i)
          // Off the plan itself: a grid centred on p(i) puts p(i) on a cell edge, where the
          // cells' losses have a kink that finite differences straddle.
          cells.push_back(supportCells(
              boxes[i - 1], x.segment<2>(L.x(i, kPx)) + Eigen::Vector2d(0.061, 0.037), grid));
        dr->setParameters(0.5, 0.1, radiiReachingDistributions(L, x, pred, *model), 1e-3);
        EmbeddingFeatureOptions features;
        features.max_rank = 20;
        dr->setSupport(cells, grid, features);
        int extra = 0;
        for (int i = 1; i <= 8; ++i) extra += static_cast<int>(dr->supportCells(i).size());
        ASSERT_GT(extra, 8);
        Eigen::VectorXd g(nlp.constraints());
        nlp.constraintValues(x, g);
        ASSERT_TRUE(g.allFinite());
        // With 16 extra rows nearly orthogonal in the kernel the inner solve's gradients carry
        // ~1e-10 of rounding, so the finite-difference Hessian (h = 1e-6) is off by up to ~3e-4:
        // at h = 3e-6 the largest difference fell to 1e-4 (noise, ~1/h), at 1e-5 the truncation
        // error took over. The Jacobian holds to 1e-6.
        checkNlpDerivatives(nlp, x, seed,
                            std::string("dr-condensed reachable ") + toString(centre) +
                                (cell_losses ? " cells" : ""),
                            5e-4);
      }
    }
}

}  // namespace
}  // namespace drcmpc::test
