#include "core/planner/problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/ocp/certificate_regularization.h"
#include "core/ocp/safety_constraint.h"
#include "core/planner/plan_check.h"

namespace drcmpc {

StateBox requestStateBox(const PlannerConfig& c, const State& ego) {
  StateBox box = c.state_bounds;
  const double py1 = c.model.step(ego, Control::Zero())[kPy];
  box.lo[kPy] = std::min(box.lo[kPy], py1);
  box.hi[kPy] = std::max(box.hi[kPy], py1);
  return box;
}

void Problem::remember(double largest_slack) {
  has_last_ = true;
  last_x1_ = point.x.segment<4>(layout.x(1, 0));
  last_slack_ = largest_slack;
}

void Problem::seedFromSoft(const Problem& soft) {
  const Eigen::Index n = layout.size();
  point.x = soft.point.x.head(n);
  point.z_L = soft.point.z_L.head(n);
  point.z_U = soft.point.z_U.head(n);
  point.lambda = soft.point.lambda;
  point.has_multipliers = true;
  has_last_ = true;
  last_x1_ = soft.last_x1_;
}

bool Problem::canShift(const State& ego, double radius) const {
  const Eigen::Vector4d scale(1.0, 1.0, 0.2, 1.0);  // [m, m, rad, m/s] per unit of radius
  return has_last_ && (ego - last_x1_).cwiseAbs().cwiseQuotient(scale).maxCoeff() <= radius;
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
        "dr_support \"reachable\" (the default) needs dr_formulation \"condensed\" (and, with "
        "dr_centre \"embedding\", dr_radius_reaches_distributions true): the lifted rows have "
        "the samples' support only, dr_support \"samples\"");
  for (const auto& [name, limits] : config_.obstacle_classes)
    if (const std::string e = limits.validate(); !e.empty())
      throw std::invalid_argument("obstacle_classes." + name + "." + e);
  config_.obstacleLimits("");  // the default class is declared
  if (model_ && model_->horizon() != config_.horizon)
    throw std::invalid_argument("model horizon " + std::to_string(model_->horizon()) +
                                " differs from the planner's " + std::to_string(config_.horizon));
  safety_kind_ = makeSafetyKind(kind_, config_, model_);
}

void PlannerProblems::resetWarmStart() {
  for (auto& [n, inst] : instances_)
    for (Problem* p : {&inst->hard, &inst->soft}) {
      p->forget();
      // The sets' own memory (the condensed rows' inner solves) too: forgetting it makes a plan
      // depend on its request alone (a study's sharded and unsharded runs agree to the last bit).
      for (SafetySet* set : p->safety) set->resetWarmStart();
    }
}

Instance& PlannerProblems::instance(int n_obs) {
  auto it = instances_.find(n_obs);
  if (it != instances_.end()) return *it->second;
  auto inst = std::make_unique<Instance>();
  for (int o = 0; o < n_obs; ++o) inst->predictors.push_back(safety_kind_->makePredictor());
  buildProblem(*inst, inst->hard, n_obs, false);
  buildProblem(*inst, inst->soft, n_obs, true);
  return *instances_.emplace(n_obs, std::move(inst)).first->second;
}

void PlannerProblems::buildProblem(Instance& inst, Problem& p, int n_obs, bool soft) {
  const int N = config_.horizon;
  p.layout = OcpLayout(N, n_obs, safety_kind_->blockRanks(), soft);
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
  for (int o = 0; o < n_obs; ++o)
    p.safety.push_back(p.nlp->addConstraintSet(
        safety_kind_->makeSet(L, o, *inst.predictors[static_cast<size_t>(o)])));
  p.nlp->finalize();
  p.solver = std::make_unique<IpoptSolver>(*p.nlp, safety_kind_->solverOptions(config_.solver));

  p.var_successor = L.successors();
  setRowSuccessors(p);
}

void PlannerProblems::setRowSuccessors(Problem& p) {
  const int N = p.layout.horizon;
  p.row_successor.resize(static_cast<size_t>(p.nlp->constraints()));
  for (int r = 0; r < p.nlp->constraints(); ++r) p.row_successor[static_cast<size_t>(r)] = r;
  const int dyn0 = p.nlp->rowOffset(p.dynamics);
  for (int r = 0; r < 4 * (N - 1); ++r)
    p.row_successor[static_cast<size_t>(dyn0 + r)] = dyn0 + r + 4;
  for (const SafetySet* s : p.safety) s->rowSuccessors(p.nlp->rowOffset(s), p.row_successor);
}

SafetyParameters PlannerProblems::safetyParameters(const Situation& s,
                                                   const Eigen::MatrixXd& radius,
                                                   int obstacle) const {
  SafetyParameters sp;
  sp.d_safe = s.d_safe;
  sp.alpha = s.alpha;
  if (radius.rows() > obstacle) sp.epsilon = radius.row(obstacle).transpose();
  sp.smoothing_gap = config_.dr_smoothing_gap;
  sp.report_support = s.request.report_support;
  return sp;
}

void PlannerProblems::setParameters(Problem& p, const Situation& s, const Eigen::MatrixXd& radius) {
  const PlanRequest& r = s.request;
  // px's target is irrelevant with the ego's default weights (0 on px); a goal sets both.
  const double x_target = r.goal ? (*r.goal)[0] : r.ego[kPx];
  const double y_target = r.goal ? (*r.goal)[1] : r.y_ref.value_or(config_.y_ref);
  p.cost->setParameters(r.u_prev, Eigen::Vector4d(x_target, y_target, 0.0, s.v_ref));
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
  for (size_t o = 0; o < p.safety.size(); ++o)
    p.safety[o]->setParameters(safetyParameters(s, radius, static_cast<int>(o)));
}

bool PlannerProblems::startPoint(Problem& p, const Situation& s, bool allow_warm) {
  const PlanRequest& r = s.request;
  const OcpLayout& L = p.layout;
  const int N = L.horizon;
  const bool warm =
      allow_warm && config_.solver.warm_start && p.canShift(r.ego, config_.warm_start_radius);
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
    for (size_t o = 0; o < p.safety.size(); ++o) p.safety[o]->prepareStart(start.x, r.obstacles[o]);
    return true;
  }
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
  for (SafetySet* set : p.safety) set->initialGuess(start.x);
  for (size_t o = 0; o < p.safety.size(); ++o) p.safety[o]->prepareStart(start.x, r.obstacles[o]);
  if (!L.soft) return false;
  // Each slack starts at its row's violation (plus a margin), so that the start is feasible. A
  // row without a value there (NaN: a condensed row whose ball holds no distribution) starts
  // with a unit slack; Ipopt moves away from it.
  Eigen::VectorXd g, lo, hi;
  for (size_t o = 0; o < p.safety.size(); ++o) {
    const SafetySet& set = *p.safety[o];
    const int obstacle = static_cast<int>(o);
    for (int i = 1; i <= N; ++i) start.x[L.slack(obstacle, i)] = 0.0;
    g.resize(set.rows());
    lo.resize(set.rows());
    hi.resize(set.rows());
    set.values(start.x, g);
    set.bounds(lo, hi);
    for (int i = 1; i <= N; ++i) {
      const int row = set.slackRow(i);
      const double excess = g[row] - hi[row];
      start.x[L.slack(obstacle, i)] = (std::isfinite(excess) ? std::max(excess, 0.0) : 1.0) + 1e-3;
    }
  }
  return false;
}

Eigen::MatrixXd PlannerProblems::distanceToDistributions(const Problem& p) const {
  Eigen::MatrixXd d(p.layout.obstacles, p.layout.horizon);
  for (size_t o = 0; o < p.safety.size(); ++o)
    p.safety[o]->distanceToDistributions(p.point.x, d.row(static_cast<Eigen::Index>(o)));
  return d;
}

void PlannerProblems::fillPlan(Problem& p, const Instance& inst, const Situation& s,
                               const Eigen::MatrixXd& radius, PlanResponse& out) {
  const OcpLayout& L = p.layout;
  const Eigen::VectorXd& x = p.point.x;
  const int N = L.horizon;
  out.clearSolution();
  out.states.assign(1, s.request.ego);
  for (int k = 0; k < N; ++k) {
    out.controls.emplace_back(x.segment<2>(L.u(k, 0)));
    out.states.emplace_back(x.segment<4>(L.x(k + 1, 0)));
  }
  out.cost = p.cost->value(x);
  // With no obstacles there are no slacks (and maxCoeff() of an empty segment is undefined).
  if (L.soft && L.obstacles > 0)
    out.max_slack = x.segment(L.slack(0, 1), L.obstacles * N).maxCoeff();
  Eigen::VectorXd plan;
  for (int o = 0; o < L.obstacles; ++o) {
    const ObstaclePredictor& predictor = *inst.predictors[static_cast<size_t>(o)];
    ObstaclePrediction pred{
        s.request.obstacles[static_cast<size_t>(o)].id, predictor.name(), {}, {}};
    for (int i = 1; i <= N; ++i) {
      stackPlan(L, x, predictor.dependence(i), plan);
      pred.predicted.push_back(predictor.mean(i, plan, nullptr));
    }
    out.obstacles.push_back(std::move(pred));
  }
  safety_kind_->describe(s.epsilon, out);
  for (size_t o = 0; o < p.safety.size(); ++o)
    p.safety[o]->report(x, safetyParameters(s, radius, static_cast<int>(o)), out);
}

double PlannerProblems::firstStepBound(Problem& p, const Situation& s,
                                       const Eigen::MatrixXd& radius) {
  double worst = -std::numeric_limits<double>::infinity();
  for (size_t o = 0; o < p.safety.size(); ++o) {
    const double b =
        p.safety[o]->exactBound(p.point.x, safetyParameters(s, radius, static_cast<int>(o)), 1);
    if (std::isfinite(b)) worst = std::max(worst, b);
  }
  return worst;
}

PlanRules PlannerProblems::rules(const Problem& p, const Situation& s, bool hard) const {
  PlanRules rules;
  rules.model = config_.model;
  rules.state_box = requestStateBox(config_, s.request.ego);
  rules.control_box = config_.control_bounds;
  rules.tolerance = config_.solver.constraint_tolerance;
  // Empty rows of N columns: a plan without obstacles has no safety rows to check.
  rules.safety_excess.resize(0, p.layout.horizon);
  rules.safety_allowance.resize(0, p.layout.horizon);
  for (size_t o = 0; o < p.safety.size(); ++o)
    p.safety[o]->addRules(p.point.x, safetyParameters(s, Eigen::MatrixXd(), static_cast<int>(o)),
                          hard, rules);
  return rules;
}

}  // namespace drcmpc
