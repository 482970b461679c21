#include "core/planner/problem.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/ocp/certificate_regularization.h"
#include "core/planner/plan_check.h"
#include "core/risk/simplex_distance.h"

namespace drcmpc {

StateBox requestStateBox(const PlannerConfig& c, const State& ego) {
  StateBox box = c.state_bounds;
  const double py1 = c.model.step(ego, Control::Zero())[kPy];
  box.lo[kPy] = std::min(box.lo[kPy], py1);
  box.hi[kPy] = std::max(box.hi[kPy], py1);
  return box;
}

void warmHardFromSoft(Instance& inst) {
  Problem& h = inst.hard;
  const Problem& s = inst.soft;
  const Eigen::Index n = h.layout.size();
  h.point.x = s.point.x.head(n);
  h.point.z_L = s.point.z_L.head(n);
  h.point.z_U = s.point.z_U.head(n);
  h.point.lambda = s.point.lambda;
  h.point.has_multipliers = true;
  h.has_last = true;
  h.last_x1 = s.last_x1;
}

PlannerProblems::PlannerProblems(PlannerKind kind, const PlannerConfig& config,
                                 std::shared_ptr<const FittedCkme> m)
    : kind_(kind), config_(config), model_(std::move(m)) {
  std::string err;
  if (!config_.solver.isValid(&err)) throw std::invalid_argument("solver options: " + err);
  if (kind_ != PlannerKind::Nmpc && !model_)
    throw std::invalid_argument(std::string(toString(kind_)) + " needs a CKME model");
  if (kind_ == PlannerKind::Drcmpc && config_.dr_support == DrSupport::Reachable && lifted())
    throw std::invalid_argument(
        "dr_support \"reachable\" needs dr_formulation \"condensed\" and "
        "dr_radius_reaches_distributions true");
  if (const std::string e = config_.obstacle_limits.validate(); !e.empty())
    throw std::invalid_argument("obstacle_limits: " + e);
  if (model_ && model_->horizon() != config_.horizon)
    throw std::invalid_argument("model horizon " + std::to_string(model_->horizon()) +
                                " differs from the planner's " + std::to_string(config_.horizon));
}

void PlannerProblems::resetWarmStart() {
  for (auto& [n, inst] : instances_) {
    inst->hard.has_last = inst->soft.has_last = false;
    // The condensed rows' inner solves start from their last solutions too: forgetting them
    // makes a plan depend on its request alone (a study's sharded and unsharded runs agree to
    // the last bit).
    for (Problem* p : {&inst->hard, &inst->soft})
      for (DrCondensedConstraint* d : p->dr_condensed) d->resetWarmStart();
  }
}

Instance& PlannerProblems::instance(int n_obs) {
  auto it = instances_.find(n_obs);
  if (it != instances_.end()) return *it->second;
  auto inst = std::make_unique<Instance>();
  for (int o = 0; o < n_obs; ++o) {
    if (kind_ == PlannerKind::Nmpc)
      inst->predictors.push_back(std::make_unique<ConstantVelocityPredictor>(config_.model.dt));
    else
      inst->predictors.push_back(std::make_unique<CkmePredictor>(model_));
  }
  buildProblem(*inst, inst->hard, n_obs, false);
  buildProblem(*inst, inst->soft, n_obs, true);
  return *instances_.emplace(n_obs, std::move(inst)).first->second;
}

double PlannerProblems::wideningFactor() const {
  // Measured on the 40-step Scenario II benchmark episode (2 obstacles, N_s = 8): widening by
  // 1.0 x the start plan's distance gave 15,293 inner failures and 12 braking steps; 1.5 x gave
  // 1,600 and 1; 3 x gave 0 and 1 (docs/design.md, decision 15). The lifted rows stay defined
  // (vacuous) there and keep the paper's widening.
  return lifted() ? 1.0 : 1.5;
}

double PlannerProblems::minimumRadius() const {
  // A ball of radius ~0 around the nominal embedding leaves the inner barrier problem almost no
  // interior (its dual is nearly a point) and Newton's method stalls: on the Scenario I
  // snapshot, radii 0 and 0.02 braked, 0.05 solved. 0.05 is the study's smallest radius.
  return kind_ == PlannerKind::Drcmpc && !lifted() ? 0.05 : 0.0;
}

void PlannerProblems::buildProblem(Instance& inst, Problem& p, int n_obs, bool soft) {
  const int N = config_.horizon;
  std::vector<int> ranks;
  if (lifted())
    for (int i = 1; i <= N; ++i) ranks.push_back(static_cast<int>(model_->dr(i).phi.cols()));
  p.layout = OcpLayout(N, n_obs, ranks, soft);
  const OcpLayout& L = p.layout;
  p.nlp = std::make_unique<Nlp>(L.size());
  Eigen::VectorXd& lo = p.nlp->lowerBounds();
  Eigen::VectorXd& hi = p.nlp->upperBounds();
  for (int k = 0; k < N; ++k) {
    lo.segment<2>(L.u(k, 0)) = config_.control_bounds.lo;
    hi.segment<2>(L.u(k, 0)) = config_.control_bounds.hi;
    lo.segment<4>(L.x(k + 1, 0)) = config_.state_bounds.lo;
    hi.segment<4>(L.x(k + 1, 0)) = config_.state_bounds.hi;
  }
  // Wide boxes on the DR certificate variables only restrict the certificates (conservative) and
  // keep Ipopt from drifting along directions the bound does not care about.
  constexpr double kBox = 1e3;
  for (int v = 6 * N; v < L.size(); ++v) {
    lo[v] = -kBox;
    hi[v] = kBox;
  }
  for (int o = 0; o < n_obs && soft; ++o)
    for (int i = 1; i <= N; ++i) lo[L.slack(o, i)] = 0.0;

  p.cost = p.nlp->addCost(std::make_unique<TrackingCost>(L, config_.weights));
  if (soft) p.nlp->addCost(std::make_unique<L1PenaltyCost>(L, config_.soft_penalty));
  if (L.hasDr() && config_.dr_certificate_regularization > 0.0)
    p.nlp->addCost(
        std::make_unique<CertificateRegularization>(L, config_.dr_certificate_regularization));
  p.dynamics = p.nlp->addConstraintSet(std::make_unique<DynamicsConstraint>(L, config_.model));
  addSafetySets(inst, p, n_obs);
  p.nlp->finalize();
  SolverOptions options = config_.solver;
  if (lifted()) {
    options.mu_strategy = config_.dr_mu_strategy;
    options.max_iterations = std::min(config_.solver.max_iterations, config_.dr_max_iterations);
  }
  p.solver = std::make_unique<IpoptSolver>(*p.nlp, options);

  p.var_successor = L.successors();
  setRowSuccessors(p);
}

void PlannerProblems::addSafetySets(Instance& inst, Problem& p, int n_obs) {
  for (int o = 0; o < n_obs; ++o) {
    const ObstaclePredictor& pred = *inst.predictors[static_cast<size_t>(o)];
    if (lifted())
      p.dr.push_back(p.nlp->addConstraintSet(std::make_unique<DrCvarConstraint>(
          p.layout, o, static_cast<const CkmePredictor&>(pred))));
    else if (kind_ == PlannerKind::Drcmpc)
      p.dr_condensed.push_back(p.nlp->addConstraintSet(std::make_unique<DrCondensedConstraint>(
          p.layout, o, static_cast<const CkmePredictor&>(pred))));
    else
      p.safety.push_back(
          p.nlp->addConstraintSet(std::make_unique<SafetyConstraint>(p.layout, o, pred)));
  }
}

void PlannerProblems::setRowSuccessors(Problem& p) {
  const int N = p.layout.horizon;
  p.row_successor.resize(static_cast<size_t>(p.nlp->constraints()));
  for (int r = 0; r < p.nlp->constraints(); ++r) p.row_successor[static_cast<size_t>(r)] = r;
  const int dyn0 = p.nlp->rowOffset(p.dynamics);
  for (int r = 0; r < 4 * (N - 1); ++r)
    p.row_successor[static_cast<size_t>(dyn0 + r)] = dyn0 + r + 4;
  std::vector<const ConstraintSet*> row_per_step(p.safety.begin(), p.safety.end());
  row_per_step.insert(row_per_step.end(), p.dr_condensed.begin(), p.dr_condensed.end());
  for (const ConstraintSet* s : row_per_step) {
    const int r0 = p.nlp->rowOffset(s);
    for (int r = 0; r < N - 1; ++r) p.row_successor[static_cast<size_t>(r0 + r)] = r0 + r + 1;
  }
  for (DrCvarConstraint* d : p.dr) {
    const int r0 = p.nlp->rowOffset(d);
    for (int i = 1; i < N; ++i) {
      if (d->samples(i) != d->samples(i + 1)) continue;
      const int rows = 2 * d->samples(i) + 1, a = r0 + d->rowOfStep(i),
                b = r0 + d->rowOfStep(i + 1);
      for (int r = 0; r < rows; ++r) p.row_successor[static_cast<size_t>(a + r)] = b + r;
    }
  }
}

void PlannerProblems::setParameters(Problem& p, const PlanRequest& r, double squared_safe_distance,
                                    double alpha, double v_ref, const Eigen::MatrixXd& eps) {
  // px's target is irrelevant with the ego's default weights (0 on px); a goal sets both.
  const double x_target = r.goal ? (*r.goal)[0] : r.ego[kPx];
  const double y_target = r.goal ? (*r.goal)[1] : r.y_ref.value_or(config_.y_ref);
  p.cost->setParameters(r.u_prev, Eigen::Vector4d(x_target, y_target, 0.0, v_ref));
  p.dynamics->setInitialState(r.ego);
  // x(1)'s position follows from x(0) alone (forward Euler): when x(0) heads across py's bound
  // no control can keep py(1) inside it, and with theta >= 0 py cannot decrease afterwards.
  // Widen py's box at every step to include py(1) so that the problem stays feasible and
  // the planner can steer back to straight; the road bound holds again as soon as it can.
  const StateBox box = requestStateBox(config_, r.ego);
  for (int k = 1; k <= p.layout.horizon; ++k) {
    const int v = p.layout.x(k, kPy);
    p.nlp->lowerBounds()[v] = box.lo[kPy];
    p.nlp->upperBounds()[v] = box.hi[kPy];
  }
  for (SafetyConstraint* s : p.safety) s->setSquaredSafeDistance(squared_safe_distance);
  for (size_t o = 0; o < p.dr.size(); ++o)
    p.dr[o]->setParameters(squared_safe_distance, alpha,
                           eps.row(static_cast<Eigen::Index>(o)).transpose());
  for (size_t o = 0; o < p.dr_condensed.size(); ++o)
    p.dr_condensed[o]->setParameters(squared_safe_distance, alpha,
                                     eps.row(static_cast<Eigen::Index>(o)).transpose(),
                                     config_.dr_smoothing_gap);
}

bool PlannerProblems::startPoint(Problem& p, const PlanRequest& r, Instance& inst,
                                 double squared_safe_distance, bool allow_warm) {
  const OcpLayout& L = p.layout;
  const int N = L.horizon;
  const Eigen::Vector4d scale(1.0, 1.0, 0.2, 1.0);  // [m, m, rad, m/s] per unit of radius
  const bool warm =
      allow_warm && p.has_last && config_.solver.warm_start &&
      ((r.ego - p.last_x1).cwiseAbs().cwiseQuotient(scale).maxCoeff() <= config_.warm_start_radius);
  PrimalDual& start = p.point;
  if (warm) {
    auto shift = [](Eigen::VectorXd& v, const std::vector<int>& succ) {
      const Eigen::VectorXd old = v;
      for (size_t k = 0; k < succ.size(); ++k) v[static_cast<Eigen::Index>(k)] = old[succ[k]];
    };
    shift(start.x, p.var_successor);
    shift(start.z_L, p.var_successor);
    shift(start.z_U, p.var_successor);
    shift(start.lambda, p.row_successor);
    // The step the shift leaves open: hold the last control and propagate the model.
    const State xN = start.x.segment<4>(L.x(N, 0));
    start.x.segment<4>(L.x(N, 0)) = config_.model.step(xN, start.x.segment<2>(L.u(N - 1, 0)))
                                        .cwiseMax(config_.state_bounds.lo)
                                        .cwiseMin(config_.state_bounds.hi);
    setSupport(p, r);
  } else {
    start.x.setZero(L.size());
    start.has_multipliers = false;
    State x = r.ego;
    const Control u = r.u_prev;
    for (int k = 0; k < N; ++k) {
      start.x.segment<2>(L.u(k, 0)) = u;
      x = config_.model.step(x, u)
              .cwiseMax(config_.state_bounds.lo)
              .cwiseMin(config_.state_bounds.hi);
      start.x.segment<4>(L.x(k + 1, 0)) = x;
    }
    for (DrCvarConstraint* d : p.dr) d->initialGuess(start.x);
    setSupport(p, r);
    if (L.soft) {
      // Each slack starts at its row's violation (plus a margin), so that the start is feasible.
      Eigen::VectorXd plan, g;
      for (int o = 0; o < L.obstacles; ++o) {
        if (L.hasDr()) {
          const DrCvarConstraint& d = *p.dr[static_cast<size_t>(o)];
          for (int i = 1; i <= N; ++i) start.x[L.slack(o, i)] = 0.0;
          g.resize(d.rows());
          d.values(start.x, g);
          for (int i = 1; i <= N; ++i)
            start.x[L.slack(o, i)] = std::max(g[d.rowOfStep(i)], 0.0) + 1e-3;
          continue;
        }
        if (!p.dr_condensed.empty()) {
          const DrCondensedConstraint& d = *p.dr_condensed[static_cast<size_t>(o)];
          for (int i = 1; i <= N; ++i) start.x[L.slack(o, i)] = 0.0;
          g.resize(d.rows());
          d.values(start.x, g);
          // A row without a minimiser (NaN) starts with a unit slack; Ipopt moves away from it.
          for (int i = 1; i <= N; ++i)
            start.x[L.slack(o, i)] =
                (std::isfinite(g[i - 1]) ? std::max(g[i - 1], 0.0) : 1.0) + 1e-3;
          continue;
        }
        for (int i = 1; i <= N; ++i) {
          const ObstaclePredictor& predictor = *inst.predictors[static_cast<size_t>(o)];
          stackPlan(L, start.x, predictor.dependence(i), plan);
          const double gap =
              squared_safe_distance -
              (start.x.segment<2>(L.x(i, kPx)) - predictor.mean(i, plan, nullptr)).squaredNorm();
          start.x[L.slack(o, i)] = std::max(gap, 0.0) + 1e-3;
        }
      }
    }
  }
  return warm;
}

void PlannerProblems::setSupport(Problem& p, const PlanRequest& r) const {
  if (p.dr_condensed.empty() || config_.dr_support != DrSupport::Reachable) return;
  // The cells of each step lie around the point of the reachable box nearest to the start
  // point's planned position: fixed during a solve (the rows' features stay constant), and
  // around where the plan will be, as a start is a shifted previous plan or a rollout.
  const OcpLayout& L = p.layout;
  std::vector<std::vector<SupportCell>> cells(static_cast<size_t>(L.horizon));
  for (int o = 0; o < L.obstacles; ++o) {
    const std::vector<PositionBox> boxes =
        reachableBoxes(r.obstacles[static_cast<size_t>(o)].state, config_.obstacle_limits,
                       config_.model.dt, L.horizon);
    for (int i = 1; i <= L.horizon; ++i)
      cells[static_cast<size_t>(i - 1)] =
          supportCells(boxes[static_cast<size_t>(i - 1)], p.point.x.segment<2>(L.x(i, kPx)),
                       config_.dr_support_grid);
    p.dr_condensed[static_cast<size_t>(o)]->setSupport(cells, config_.dr_support_grid,
                                                       supportFeatureOptions(config_.features));
  }
}

Eigen::MatrixXd PlannerProblems::distanceToDistributions(const Problem& p,
                                                         const Instance& inst) const {
  const OcpLayout& L = p.layout;
  Eigen::MatrixXd d(L.obstacles, L.horizon);
  Eigen::VectorXd plan, z;
  for (int o = 0; o < L.obstacles; ++o) {
    const auto& cp = static_cast<const CkmePredictor&>(*inst.predictors[static_cast<size_t>(o)]);
    for (int i = 1; i <= L.horizon; ++i) {
      stackPlan(L, p.point.x, i - 1, plan);
      cp.context(i, plan, z);
      const Eigen::VectorXd beta = model_->sampleWeights(model_->step(i).beta(z));
      d(o, i - 1) = mmdDistanceToSimplex(model_->dr(i).phi, beta).distance;
    }
  }
  return d;
}

void PlannerProblems::fillPlan(const Problem& p, const Instance& inst, const PlanRequest& r,
                               double squared_safe_distance, double alpha,
                               const Eigen::VectorXd& eps, const Eigen::MatrixXd& eps_eff,
                               PlanResponse& out) {
  const OcpLayout& L = p.layout;
  const Eigen::VectorXd& x = p.point.x;
  const int N = L.horizon;
  out.states.assign(1, r.ego);
  out.controls.clear();
  for (int k = 0; k < N; ++k) {
    out.controls.emplace_back(x.segment<2>(L.u(k, 0)));
    out.states.emplace_back(x.segment<4>(L.x(k + 1, 0)));
  }
  out.cost = p.cost->value(x);
  out.max_slack = 0.0;
  // With no obstacles there are no slacks (and maxCoeff() of an empty segment is undefined).
  if (L.soft && L.obstacles > 0)
    out.max_slack = x.segment(L.slack(0, 1), L.obstacles * N).maxCoeff();
  Eigen::VectorXd plan;
  out.obstacles.clear();
  for (int o = 0; o < L.obstacles; ++o) {
    const ObstaclePredictor& predictor = *inst.predictors[static_cast<size_t>(o)];
    ObstaclePrediction pred{r.obstacles[static_cast<size_t>(o)].id, predictor.name(), {}};
    for (int i = 1; i <= N; ++i) {
      stackPlan(L, x, predictor.dependence(i), plan);
      pred.predicted.push_back(predictor.mean(i, plan, nullptr));
    }
    out.obstacles.push_back(std::move(pred));
  }
  out.risk.clear();
  out.epsilon.clear();
  out.epsilon_effective.clear();
  out.dr_support.clear();
  out.dr_support_margin.clear();
  if (kind_ != PlannerKind::Drcmpc) return;
  out.dr_support = toString(supportReachable() ? DrSupport::Reachable : DrSupport::Samples);
  out.epsilon.assign(eps.data(), eps.data() + eps.size());
  for (int o = 0; o < L.obstacles; ++o) {
    const auto& cp = static_cast<const CkmePredictor&>(*inst.predictors[static_cast<size_t>(o)]);
    std::vector<double> bounds;
    for (int i = 1; i <= N; ++i) {
      stackPlan(L, x, i - 1, plan);
      Eigen::VectorXd z;
      cp.context(i, plan, z);
      const DrStepData& dr = model_->dr(i);
      const Eigen::MatrixXd ph = dr.Y.rowwise() + cp.base(i).transpose();
      CertifiedBoundInput in;
      in.c = (ph.rowwise() - x.segment<2>(L.x(i, kPx)).transpose()).rowwise().squaredNorm();
      in.c = (squared_safe_distance - in.c.array()).matrix();
      in.beta = model_->sampleWeights(model_->step(i).beta(z));
      in.phi = dr.phi;
      in.epsilon = eps_eff(o, i - 1);
      in.alpha = alpha;
      // The same support as the rows (the reachable cells and their margin, if any).
      if (!p.dr_condensed.empty())
        p.dr_condensed[static_cast<size_t>(o)]->extendCertifiedInput(i, x.segment<2>(L.x(i, kPx)),
                                                                     in);
      bound_solver_.solve(in, 1e-10, bound_result_);
      // The solver's bound is the objective at its final feasible point: >= B, and within
      // 1e-10 of it once converged. max_j c_j is another upper bound of B (every distribution's
      // CVaR of c is at most max_j c_j); it keeps an inner solve that stalled (a ball of radius
      // ~0 touching the simplex) from reporting a loose positive bound for far-away samples.
      bounds.push_back(std::min(bound_result_.bound, in.c.maxCoeff()));
    }
    out.risk.push_back(std::move(bounds));
    const Eigen::VectorXd row = eps_eff.row(o).transpose();
    out.epsilon_effective.emplace_back(row.data(), row.data() + row.size());
    if (supportReachable()) {
      std::vector<double> margin;
      for (int i = 1; i <= N; ++i)
        margin.push_back(p.dr_condensed[static_cast<size_t>(o)]->supportMargin(i));
      out.dr_support_margin.push_back(std::move(margin));
    }
  }
}

Eigen::MatrixXd PlannerProblems::safetyExcess(const Problem& p, bool with_slack) const {
  const OcpLayout& L = p.layout;
  Eigen::VectorXd x = p.point.x;
  if (L.soft && !with_slack && L.obstacles > 0)
    x.segment(L.slack(0, 1), L.obstacles * L.horizon).setZero();
  Eigen::MatrixXd excess(static_cast<Eigen::Index>(p.safety.size()), L.horizon);
  Eigen::VectorXd g(L.horizon), lo(L.horizon), hi(L.horizon);
  for (size_t o = 0; o < p.safety.size(); ++o) {
    p.safety[o]->values(x, g);
    p.safety[o]->bounds(lo, hi);
    excess.row(static_cast<Eigen::Index>(o)) = (g - hi).transpose();
  }
  return excess;
}

Eigen::MatrixXd PlannerProblems::safetyAllowance(const Problem& p, const Instance& inst,
                                                 const StateBox& box) const {
  const OcpLayout& L = p.layout;
  const Eigen::Vector2d move(boundMove(box.lo[kPx], box.hi[kPx]),
                             boundMove(box.lo[kPy], box.hi[kPy]));
  Eigen::MatrixXd allowance(static_cast<Eigen::Index>(p.safety.size()), L.horizon);
  Eigen::VectorXd plan;
  Eigen::MatrixXd dq;
  for (size_t o = 0; o < p.safety.size(); ++o) {
    const ObstaclePredictor& predictor = *inst.predictors[o];
    for (int i = 1; i <= L.horizon; ++i) {
      stackPlan(L, p.point.x, predictor.dependence(i), plan);
      const Eigen::Vector2d r = p.point.x.segment<2>(L.x(i, kPx)) - predictor.mean(i, plan, &dq);
      // d(-||r||^2) = -2 r^T (dp - dq dplan); every position moves by at most `move`.
      const Eigen::VectorXd plan_move = move.replicate(plan.size() / 2, 1);
      const Eigen::Vector2d dr =
          move +
          (plan.size() > 0 ? Eigen::Vector2d(dq.cwiseAbs() * plan_move) : Eigen::Vector2d::Zero());
      allowance(static_cast<Eigen::Index>(o), i - 1) = 2.0 * r.norm() * dr.norm();
    }
  }
  return allowance;
}

}  // namespace drcmpc
