// The worked example of docs/robustness.md: one step of one plan, its samples, the reachable
// support's cells, and the worst-case distribution the certificate's dual returns on each
// support, before (samples) and after (reachable).
//
//   build/bin/robustness_example MODEL.json [epsilon] [ego_px] [ego_py]
//
// It plans the Scenario I snapshot (obstacle (10, 0.5, 0, 1)) with the ego at (ego_px, ego_py,
// 0, 10) on the samples' support, picks the step whose exact bound is closest to 0 and prints,
// for that step and plan, both certificates with their worst-case distributions (markdown).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/planner/planner.h"
#include "core/predict/reachable_set.h"
#include "core/risk/certified_bound.h"
#include "core/risk/dr_condensed_constraint.h"
#include "core/risk/reachable_support.h"
#include "io/model_json.h"

using namespace drcmpc;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MODEL.json [epsilon] [ego_px] [ego_py]\n", argv[0]);
    return 2;
  }
  try {
    auto model = std::make_shared<const FittedCkme>(loadModelFile(argv[1]));
    const double eps = argc > 2 ? std::stod(argv[2]) : 0.1;
    PlannerConfig config;
    config.solver.max_cpu_time = 60.0;
    PlanRequest req;
    req.request_id = "robustness-example";
    req.planner = "drcmpc";
    req.ego =
        State(argc > 3 ? std::stod(argv[3]) : 6.0, argc > 4 ? std::stod(argv[4]) : 0.9, 0.0, 10.0);
    req.obstacles.push_back({"obstacle-1", State(10.0, 0.5, 0.0, 1.0)});
    req.epsilon = eps;
    PlannerSuite suite(config, model);
    const PlanResponse r = suite.plan(req);
    if (r.status != PlanStatus::Solved) {
      std::fprintf(stderr, "the samples' plan is %s: %s\n", toString(r.status), r.message.c_str());
      return 1;
    }
    // The step whose exact bound is closest to 0 (the most active).
    int step = 1;
    for (int i = 1; i <= config.horizon; ++i)
      if (std::abs(r.risk[0][static_cast<size_t>(i - 1)]) <
          std::abs(r.risk[0][static_cast<size_t>(step - 1)]))
        step = i;
    const Eigen::Vector2d p = r.states[static_cast<size_t>(step)].head<2>();
    CkmePredictor pred(model);
    pred.prepare(req.ego, req.obstacles[0].state);
    Eigen::VectorXd plan(2 * (step - 1)), z;
    for (int k = 1; k < step; ++k)
      plan.segment<2>(2 * (k - 1)) = r.states[static_cast<size_t>(k)].head<2>();
    pred.context(step, plan, z);
    const DrStepData& dr = model->dr(step);
    const Eigen::VectorXd beta = model->sampleWeights(model->step(step).beta(z));
    const int m = static_cast<int>(dr.Y.rows());
    const Eigen::Vector2d base = pred.base(step);

    // Samples' support, as the planner certifies it.
    CertifiedBoundInput s;
    s.c.resize(m);
    for (int j = 0; j < m; ++j)
      s.c[j] = config.d_safe - (p - base - dr.Y.row(j).transpose()).squaredNorm();
    s.beta = beta;
    s.phi = dr.phi;
    s.epsilon = r.epsilon_effective[0][static_cast<size_t>(step - 1)];
    s.alpha = config.alpha;
    const CertifiedBoundResult before = certifiedBound(s, 1e-10);

    // Reachable support: the cells around the point of R_i nearest to p(i), put on step i of
    // the planner's own condensed rows, which extend the certified input as fillPlan does.
    const PositionBox box = reachableBoxes(
        req.obstacles[0].state, config.obstacleLimits(req.obstacles[0].obstacle_class),
        config.model.dt, config.horizon)[static_cast<size_t>(step - 1)];
    std::vector<std::vector<SupportCell>> cells_per_step(static_cast<size_t>(config.horizon));
    cells_per_step[static_cast<size_t>(step - 1)] = supportCells(box, p, config.dr_support_grid);
    const std::vector<SupportCell>& cells = cells_per_step[static_cast<size_t>(step - 1)];
    const int g = static_cast<int>(cells.size());
    DrCondensedConstraint rows(OcpLayout(config.horizon, 1, {}, false), 0, pred);
    rows.setParameters(config.d_safe, config.alpha,
                       Eigen::VectorXd::Constant(config.horizon, s.epsilon),
                       config.dr_smoothing_gap);
    rows.setSupport(cells_per_step, config.dr_support_grid, supportFeatureOptions(config.features));
    CertifiedBoundInput a = s;
    rows.extendCertifiedInput(step, p, a);
    const double length = model->model().steps[static_cast<size_t>(step - 1)].output_length_scale;
    const CertifiedBoundResult after = certifiedBound(a, 1e-10);

    std::printf(
        "step %d of the samples' plan at epsilon %.3g (effective %.3g): p(i) = (%.3f, %.3f); "
        "output length scale %.3g m; reachable box [%.3f, %.3f] x [%.3f, %.3f], nearest "
        "point (%.3f, %.3f) at %.3f m\n\n",
        step, eps, s.epsilon, p[0], p[1], length, box.lo[0], box.hi[0], box.lo[1], box.hi[1],
        box.nearest(p)[0], box.nearest(p)[1], (p - box.nearest(p)).norm());
    std::printf(
        "| point | position [m] | distance to p(i) [m] | loss c [m^2] | nominal weight | "
        "worst case, samples | worst case, reachable |\n|---|---|---|---|---|---|---|\n");
    for (int j = 0; j < m + g; ++j) {
      const Eigen::Vector2d q = j < m ? Eigen::Vector2d(base + dr.Y.row(j).transpose())
                                      : cells[static_cast<size_t>(j - m)].centre;
      const double d = j < m ? (p - q).norm() : std::sqrt(std::max(0.0, config.d_safe - a.c[j]));
      std::printf("| %s%d | (%.3f, %.3f) | %.3f | %.3f | %.3f | %s | %.3f |\n",
                  j < m ? "sample " : "cell ", j < m ? j + 1 : j - m + 1, q[0], q[1], d, a.c[j],
                  a.beta[j], j < m ? std::to_string(before.mu[j]).substr(0, 5).c_str() : "-",
                  after.mu[j]);
    }
    std::printf(
        "\nexact bound: samples %.4f m^2, reachable %.4f m^2 (<= 0: the constraint holds); "
        "worst-case mass off the samples: %.3f\n",
        before.bound, after.bound, after.mu.tail(g).sum());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
