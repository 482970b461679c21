// The one receding-horizon planner that NMPC, CMPC and DRCMPC share; they differ only in the
// predictor of each obstacle and in the safety constraint set (point or DR-CVaR).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/ocp/certificate_regularization.h"
#include "core/ocp/dynamics_constraint.h"
#include "core/ocp/nlp.h"
#include "core/ocp/safety_constraint.h"
#include "core/ocp/tracking_cost.h"
#include "core/planner/planner.h"
#include "core/planner/request_validation.h"
#include "core/risk/certified_bound.h"
#include "core/risk/dr_condensed_constraint.h"
#include "core/risk/dr_cvar_constraint.h"
#include "core/risk/simplex_distance.h"
#include "core/solver/ipopt_solver.h"

namespace drcmpc {

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::Solved:
      return "solved";
    case PlanStatus::SolvedSoft:
      return "solved_soft";
    case PlanStatus::Fallback:
      return "fallback";
    case PlanStatus::Invalid:
      return "invalid";
  }
  return "invalid";
}

const char* toString(PlannerKind k) {
  switch (k) {
    case PlannerKind::Nmpc:
      return "nmpc";
    case PlannerKind::Cmpc:
      return "cmpc";
    case PlannerKind::Drcmpc:
      return "drcmpc";
  }
  return "nmpc";
}

PlannerKind plannerKindFromName(const std::string& n) {
  if (n == "nmpc") return PlannerKind::Nmpc;
  if (n == "cmpc") return PlannerKind::Cmpc;
  if (n == "drcmpc") return PlannerKind::Drcmpc;
  throw std::invalid_argument("unknown planner '" + n + "' (expected nmpc, cmpc or drcmpc)");
}

void brakingPlan(const PlannerConfig& c, const State& x0, std::vector<Control>& controls,
                 std::vector<State>& states) {
  controls.clear();
  states.assign(1, x0);
  for (int k = 0; k < c.horizon; ++k) {
    const State& x = states.back();
    // Stop exactly at v = 0 rather than integrating into reverse.
    const double a = std::max(c.control_bounds.lo[kAccel], -x[kV] / c.model.dt);
    // Straighten the wheels' heading onto the road axis (theta -> 0 mod 2 pi) while braking:
    // with straight wheels a car heading out keeps drifting; with theta >= 0 (docs/problem.md
    // section 2) a plan that has crossed py's bound can never come back, so every later
    // problem would be infeasible. The steering reaches theta = 0 in one step when it can
    // (no overshoot below the bound) and saturates otherwise.
    const double heading =
        x[kTheta] > std::numbers::pi ? x[kTheta] - 2.0 * std::numbers::pi : x[kTheta];
    double delta = 0.0;
    if (x[kV] > 0.0)
      delta = std::clamp(std::atan(-heading * c.model.wheelbase / (x[kV] * c.model.dt)),
                         c.control_bounds.lo[kSteer], c.control_bounds.hi[kSteer]);
    const Control u(a, delta);
    controls.push_back(u);
    states.push_back(c.model.step(x, u));
  }
}

namespace {

// The condensed DR rows are undefined (the inner problem is unbounded) where the MMD ball holds
// no distribution, so Ipopt must step back from there. Measured on the 40-step Scenario II
// benchmark episode (2 obstacles, N_s = 8): widening by 1.0 x the start plan's distance gave
// 15,293 inner failures and 12 braking steps; 1.5 x gave 1,600 and 1; 3 x gave 0 and 1.
constexpr double kCondensedWideningFactor = 1.5;

// One NLP (hard or soft) for a fixed obstacle count, with its solver and last solution.
struct Problem {
  OcpLayout layout;
  std::unique_ptr<Nlp> nlp;
  TrackingCost* cost = nullptr;
  DynamicsConstraint* dynamics = nullptr;
  std::vector<SafetyConstraint*> safety;
  std::vector<DrCvarConstraint*> dr;                 // lifted DRCMPC
  std::vector<DrCondensedConstraint*> dr_condensed;  // condensed DRCMPC
  std::unique_ptr<IpoptSolver> solver;
  std::vector<int> var_successor, row_successor;
  PrimalDual point;
  bool has_last = false;
  State last_x1 = State::Zero();
};

// Everything for one obstacle count: the obstacles' predictors, shared by both problems.
struct Instance {
  std::vector<std::unique_ptr<ObstaclePredictor>> predictors;
  Problem hard, soft;
};

class MpcPlanner final : public Planner {
 public:
  MpcPlanner(PlannerKind kind, const PlannerConfig& config, std::shared_ptr<const FittedCkme> m)
      : kind_(kind), c_(config), model_(std::move(m)) {
    std::string err;
    if (!c_.solver.isValid(&err)) throw std::invalid_argument("solver options: " + err);
    if (kind_ != PlannerKind::Nmpc && !model_)
      throw std::invalid_argument(std::string(toString(kind_)) + " needs a CKME model");
    if (model_ && model_->horizon() != c_.horizon)
      throw std::invalid_argument("model horizon " + std::to_string(model_->horizon()) +
                                  " differs from the planner's " + std::to_string(c_.horizon));
  }
  PlannerKind kind() const override { return kind_; }
  // DRCMPC with the certificate variables in the NLP (PlannerConfig::dr_formulation).
  bool lifted() const {
    return kind_ == PlannerKind::Drcmpc && c_.dr_formulation == DrFormulation::Lifted;
  }
  void resetWarmStart() override {
    for (auto& [n, inst] : instances_) inst->hard.has_last = inst->soft.has_last = false;
  }
  PlanResponse plan(const PlanRequest& request) noexcept override;

 private:
  Instance& instance(int obstacles);
  void buildProblem(Instance& inst, Problem& p, int obstacles, bool soft);
  void setParameters(Problem& p, const PlanRequest& r, double d_safe, double alpha, double v_ref,
                     const Eigen::MatrixXd& eps);
  // Per obstacle and step: the MMD distance from the CKME embedding at the start point's plan
  // to the nearest distribution (core/risk/simplex_distance.h).
  Eigen::MatrixXd distanceToDistributions(const Problem& p, const Instance& inst) const;
  bool startPoint(Problem& p, const PlanRequest& r, Instance& inst, double d_safe, bool allow_warm);
  void fillPlan(const Problem& p, const Instance& inst, const PlanRequest& r, double d_safe,
                double alpha, const Eigen::VectorXd& eps, const Eigen::MatrixXd& eps_eff,
                PlanResponse& out);

  PlannerKind kind_;
  PlannerConfig c_;
  std::shared_ptr<const FittedCkme> model_;
  std::map<int, std::unique_ptr<Instance>> instances_;
  CertifiedBoundSolver bound_solver_;  // reused: no allocation per certified bound
  CertifiedBoundResult bound_result_;
};

Instance& MpcPlanner::instance(int n_obs) {
  auto it = instances_.find(n_obs);
  if (it != instances_.end()) return *it->second;
  auto inst = std::make_unique<Instance>();
  for (int o = 0; o < n_obs; ++o) {
    if (kind_ == PlannerKind::Nmpc)
      inst->predictors.push_back(std::make_unique<ConstantVelocityPredictor>(c_.model.dt));
    else
      inst->predictors.push_back(std::make_unique<CkmePredictor>(model_));
  }
  buildProblem(*inst, inst->hard, n_obs, false);
  buildProblem(*inst, inst->soft, n_obs, true);
  return *instances_.emplace(n_obs, std::move(inst)).first->second;
}

void MpcPlanner::buildProblem(Instance& inst, Problem& p, int n_obs, bool soft) {
  const int N = c_.horizon;
  std::vector<int> ranks;
  if (lifted())
    for (int i = 1; i <= N; ++i) ranks.push_back(static_cast<int>(model_->dr(i).phi.cols()));
  p.layout = OcpLayout(N, n_obs, ranks, soft);
  const OcpLayout& L = p.layout;
  p.nlp = std::make_unique<Nlp>(L.size());
  Eigen::VectorXd& lo = p.nlp->lowerBounds();
  Eigen::VectorXd& hi = p.nlp->upperBounds();
  for (int k = 0; k < N; ++k) {
    lo.segment<2>(L.u(k, 0)) = c_.control_bounds.lo;
    hi.segment<2>(L.u(k, 0)) = c_.control_bounds.hi;
    lo.segment<4>(L.x(k + 1, 0)) = c_.state_bounds.lo;
    hi.segment<4>(L.x(k + 1, 0)) = c_.state_bounds.hi;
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

  p.cost = p.nlp->addCost(std::make_unique<TrackingCost>(L, c_.weights));
  if (soft) p.nlp->addCost(std::make_unique<L1PenaltyCost>(L, c_.soft_penalty));
  if (L.hasDr() && c_.dr_certificate_regularization > 0.0)
    p.nlp->addCost(
        std::make_unique<CertificateRegularization>(L, c_.dr_certificate_regularization));
  p.dynamics = p.nlp->addConstraintSet(std::make_unique<DynamicsConstraint>(L, c_.model));
  for (int o = 0; o < n_obs; ++o) {
    const ObstaclePredictor& predictor = *inst.predictors[static_cast<size_t>(o)];
    if (lifted())
      p.dr.push_back(p.nlp->addConstraintSet(
          std::make_unique<DrCvarConstraint>(L, o, static_cast<const CkmePredictor&>(predictor))));
    else if (kind_ == PlannerKind::Drcmpc)
      p.dr_condensed.push_back(p.nlp->addConstraintSet(std::make_unique<DrCondensedConstraint>(
          L, o, static_cast<const CkmePredictor&>(predictor))));
    else
      p.safety.push_back(p.nlp->addConstraintSet(
          std::make_unique<SafetyConstraint>(L, o, *inst.predictors[static_cast<size_t>(o)])));
  }
  p.nlp->finalize();
  SolverOptions options = c_.solver;
  if (lifted()) {
    options.mu_strategy = c_.dr_mu_strategy;
    options.max_iterations = std::min(c_.solver.max_iterations, c_.dr_max_iterations);
  }
  p.solver = std::make_unique<IpoptSolver>(*p.nlp, options);

  p.var_successor = L.successors();
  // Constraint rows shift by one step within each set of per-step rows.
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

void MpcPlanner::setParameters(Problem& p, const PlanRequest& r, double d_safe, double alpha,
                               double v_ref, const Eigen::MatrixXd& eps) {
  // px's target is irrelevant with the ego's default weights (0 on px); a goal sets both.
  const double x_target = r.goal ? (*r.goal)[0] : r.ego[kPx];
  const double y_target = r.goal ? (*r.goal)[1] : r.y_ref.value_or(c_.y_ref);
  p.cost->setParameters(r.u_prev, Eigen::Vector4d(x_target, y_target, 0.0, v_ref));
  p.dynamics->setInitialState(r.ego);
  // x(1)'s position follows from x(0) alone (forward Euler): when x(0) heads across py's bound
  // no control can keep py(1) inside it, and with theta >= 0 py cannot decrease afterwards.
  // Widen py's box at every step to include py(1) so that the problem stays feasible and
  // the planner can steer back to straight; the road bound holds again as soon as it can.
  const double py1 = c_.model.step(r.ego, Control::Zero())[kPy];
  for (int k = 1; k <= p.layout.horizon; ++k) {
    const int v = p.layout.x(k, kPy);
    p.nlp->lowerBounds()[v] = std::min(c_.state_bounds.lo[kPy], py1);
    p.nlp->upperBounds()[v] = std::max(c_.state_bounds.hi[kPy], py1);
  }
  for (SafetyConstraint* s : p.safety) s->setSafeDistance(d_safe);
  for (size_t o = 0; o < p.dr.size(); ++o)
    p.dr[o]->setParameters(d_safe, alpha, eps.row(static_cast<Eigen::Index>(o)).transpose());
  for (size_t o = 0; o < p.dr_condensed.size(); ++o)
    p.dr_condensed[o]->setParameters(
        d_safe, alpha, eps.row(static_cast<Eigen::Index>(o)).transpose(), c_.dr_smoothing_gap);
}

// Fills p.point with a start; returns whether it is a warm start.
bool MpcPlanner::startPoint(Problem& p, const PlanRequest& r, Instance& inst, double d_safe,
                            bool allow_warm) {
  const OcpLayout& L = p.layout;
  const int N = L.horizon;
  const Eigen::Vector4d scale(1.0, 1.0, 0.2, 1.0);  // [m, m, rad, m/s] per unit of radius
  const bool warm =
      allow_warm && p.has_last && c_.solver.warm_start &&
      ((r.ego - p.last_x1).cwiseAbs().cwiseQuotient(scale).maxCoeff() <= c_.warm_start_radius);
  PrimalDual& pt = p.point;
  if (warm) {
    auto shift = [](Eigen::VectorXd& v, const std::vector<int>& succ) {
      const Eigen::VectorXd old = v;
      for (size_t k = 0; k < succ.size(); ++k) v[static_cast<Eigen::Index>(k)] = old[succ[k]];
    };
    shift(pt.x, p.var_successor);
    shift(pt.z_L, p.var_successor);
    shift(pt.z_U, p.var_successor);
    shift(pt.lambda, p.row_successor);
    // The step the shift leaves open: hold the last control and propagate the model.
    const State xN = pt.x.segment<4>(L.x(N, 0));
    pt.x.segment<4>(L.x(N, 0)) = c_.model.step(xN, pt.x.segment<2>(L.u(N - 1, 0)))
                                     .cwiseMax(c_.state_bounds.lo)
                                     .cwiseMin(c_.state_bounds.hi);
  } else {
    pt.x.setZero(L.size());
    pt.has_multipliers = false;
    State x = r.ego;
    const Control u = r.u_prev;
    for (int k = 0; k < N; ++k) {
      pt.x.segment<2>(L.u(k, 0)) = u;
      x = c_.model.step(x, u).cwiseMax(c_.state_bounds.lo).cwiseMin(c_.state_bounds.hi);
      pt.x.segment<4>(L.x(k + 1, 0)) = x;
    }
    for (DrCvarConstraint* d : p.dr) d->initialGuess(pt.x);
    if (L.soft) {
      // Each slack starts at its row's violation (plus a margin), so that the start is feasible.
      Eigen::VectorXd plan, g;
      for (int o = 0; o < L.obstacles; ++o) {
        if (L.hasDr()) {
          const DrCvarConstraint& d = *p.dr[static_cast<size_t>(o)];
          for (int i = 1; i <= N; ++i) pt.x[L.slack(o, i)] = 0.0;
          g.resize(d.rows());
          d.values(pt.x, g);
          for (int i = 1; i <= N; ++i)
            pt.x[L.slack(o, i)] = std::max(g[d.rowOfStep(i)], 0.0) + 1e-3;
          continue;
        }
        if (!p.dr_condensed.empty()) {
          const DrCondensedConstraint& d = *p.dr_condensed[static_cast<size_t>(o)];
          for (int i = 1; i <= N; ++i) pt.x[L.slack(o, i)] = 0.0;
          g.resize(d.rows());
          d.values(pt.x, g);
          // A row without a minimiser (NaN) starts with a unit slack; Ipopt moves away from it.
          for (int i = 1; i <= N; ++i)
            pt.x[L.slack(o, i)] = (std::isfinite(g[i - 1]) ? std::max(g[i - 1], 0.0) : 1.0) + 1e-3;
          continue;
        }
        for (int i = 1; i <= N; ++i) {
          const ObstaclePredictor& pr = *inst.predictors[static_cast<size_t>(o)];
          stackPlan(L, pt.x, pr.dependence(i), plan);
          const double gap =
              d_safe - (pt.x.segment<2>(L.x(i, kPx)) - pr.mean(i, plan, nullptr)).squaredNorm();
          pt.x[L.slack(o, i)] = std::max(gap, 0.0) + 1e-3;
        }
      }
    }
  }
  return warm;
}

Eigen::MatrixXd MpcPlanner::distanceToDistributions(const Problem& p, const Instance& inst) const {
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

void MpcPlanner::fillPlan(const Problem& p, const Instance& inst, const PlanRequest& r,
                          double d_safe, double alpha, const Eigen::VectorXd& eps,
                          const Eigen::MatrixXd& eps_eff, PlanResponse& out) {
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
  if (L.soft) out.max_slack = x.segment(L.slack(0, 1), L.obstacles * N).maxCoeff();
  Eigen::VectorXd plan;
  out.obstacles.clear();
  for (int o = 0; o < L.obstacles; ++o) {
    const ObstaclePredictor& pr = *inst.predictors[static_cast<size_t>(o)];
    ObstaclePrediction pred{r.obstacles[static_cast<size_t>(o)].id, pr.name(), {}};
    for (int i = 1; i <= N; ++i) {
      stackPlan(L, x, pr.dependence(i), plan);
      pred.predicted.push_back(pr.mean(i, plan, nullptr));
    }
    out.obstacles.push_back(std::move(pred));
  }
  out.risk.clear();
  if (kind_ != PlannerKind::Drcmpc) return;
  out.epsilon.assign(eps.data(), eps.data() + eps.size());
  out.epsilon_effective.clear();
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
      in.c = (d_safe - in.c.array()).matrix();
      in.beta = model_->sampleWeights(model_->step(i).beta(z));
      in.phi = dr.phi;
      in.epsilon = eps_eff(o, i - 1);
      in.alpha = alpha;
      bound_solver_.solve(in, 1e-10, bound_result_);
      bounds.push_back(bound_result_.bound);
    }
    out.risk.push_back(std::move(bounds));
    const Eigen::VectorXd row = eps_eff.row(o).transpose();
    out.epsilon_effective.emplace_back(row.data(), row.data() + row.size());
  }
}

PlanResponse MpcPlanner::plan(const PlanRequest& request) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResponse out;
  out.request_id = request.request_id;
  out.planner = toString(kind_);
  if (model_) {
    out.model_name = model_->model().name;
    out.model_version = model_->model().version;
  }
  auto finish = [&]() -> PlanResponse {
    // Report the state as requested, not its clamp into the bounds (they differ by <= 1e-6).
    if (!out.states.empty()) out.states.front() = request.ego;
    out.solve_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  auto invalid = [&](const std::string& field, const std::string& msg) {
    out.status = PlanStatus::Invalid;
    out.field = field;
    out.message = field + ": " + msg;
    return finish();
  };
  PlanRequest r = request;
  try {
    if (auto err = validateRequest(r, c_)) return invalid(err->field, err->message);
    // Validation allows a solver-tolerance excursion past the bounds; the NLP gets the clamp.
    r.ego = r.ego.cwiseMax(c_.state_bounds.lo).cwiseMin(c_.state_bounds.hi);
    r.u_prev = r.u_prev.cwiseMax(c_.control_bounds.lo).cwiseMin(c_.control_bounds.hi);
    const double d_safe = r.d_safe.value_or(c_.d_safe);
    const double alpha = r.alpha.value_or(c_.alpha);
    const double v_ref = r.v_ref.value_or(c_.v_ref);
    Eigen::VectorXd eps = Eigen::VectorXd::Constant(c_.horizon, r.epsilon.value_or(c_.epsilon));
    if (r.epsilon_from_model && kind_ == PlannerKind::Drcmpc) {
      for (int i = 1; i <= c_.horizon; ++i) {
        const auto& e = model_->model().steps[static_cast<size_t>(i - 1)].epsilon;
        if (!e)
          return invalid("epsilon", "is \"model\" but model '" + model_->model().name +
                                        "' has no calibrated epsilon for step " +
                                        std::to_string(i));
        eps[i - 1] = *e;
      }
    }
    Instance* inst = &instance(static_cast<int>(r.obstacles.size()));
    for (size_t o = 0; o < r.obstacles.size(); ++o)
      inst->predictors[o]->prepare(r.ego, r.obstacles[o].state);

    // Effective radii per obstacle and step: the requested ones, widened (by default) so that
    // the MMD ball always reaches a distribution; fixed from the hard problem's start point.
    const Eigen::MatrixXd eps_req =
        eps.transpose().replicate(static_cast<Eigen::Index>(r.obstacles.size()), 1);
    Eigen::MatrixXd eps_eff = eps_req;
    const bool widen = kind_ == PlannerKind::Drcmpc && c_.dr_radius_reaches_distributions;
    for (Problem* p : {&inst->hard, &inst->soft}) {
      setParameters(*p, r, d_safe, alpha, v_ref, eps_eff);
      // DRCMPC starts cold (PlannerConfig::dr_warm_start); the previous solution is kept for
      // one warm retry of the hard problem if the cold solve fails.
      const bool dr_cold = lifted() && c_.dr_warm_start == DrWarmStart::Cold;
      const bool can_retry_warm = dr_cold && p == &inst->hard && p->has_last;
      PrimalDual previous;
      if (can_retry_warm) previous = p->point;
      bool warm = startPoint(*p, r, *inst, d_safe, !dr_cold);
      if (widen) {
        // Each problem's own start point must see a ball that reaches a distribution (the soft
        // problem starts elsewhere than the hard one); the radii only ever grow. The condensed
        // rows are undefined where the ball holds no distribution, so they get room for the
        // distance to grow as the plan moves during the solve (docs/design.md, decision 15).
        const double factor = lifted() ? 1.0 : kCondensedWideningFactor;
        eps_eff = eps_eff.cwiseMax(eps_req + factor * distanceToDistributions(*p, *inst));
        setParameters(*p, r, d_safe, alpha, v_ref, eps_eff);
      }
      const bool with_multipliers = warm && !(lifted() && c_.dr_warm_start == DrWarmStart::Primal);
      SolveSummary s = p->solver->solve(p->point, with_multipliers);
      out.iterations += s.iterations;
      if (can_retry_warm && !s.usable()) {
        p->point = std::move(previous);
        if (startPoint(*p, r, *inst, d_safe, true)) {
          warm = true;
          s = p->solver->solve(p->point, true);
          out.iterations += s.iterations;
        }
      }
      if (widen && s.usable() && p == &inst->hard) {
        // The weights moved with the plan: if the ball no longer reaches a distribution at the
        // solution, widen it there and re-solve once from the solution.
        const Eigen::MatrixXd needed = eps_req + distanceToDistributions(*p, *inst);
        if ((needed.array() > eps_eff.array() + 1e-9).any()) {
          eps_eff = eps_eff.cwiseMax(needed);
          setParameters(*p, r, d_safe, alpha, v_ref, eps_eff);
          s = p->solver->solve(p->point, true);
          out.iterations += s.iterations;
          if (!s.usable()) {
            // From the old solution at mu_init_warm the widened constraint starts violated and
            // the barrier cannot recover; a cold start at the widened radii usually can.
            startPoint(*p, r, *inst, d_safe, false);
            warm = false;
            s = p->solver->solve(p->point, false);
            out.iterations += s.iterations;
          }
        }
      }
      out.solver_status = toString(s.status);
      if (p == &inst->hard) out.warm_started = warm;
      if (!s.usable()) {
        p->has_last = false;
        out.message += std::string(p == &inst->hard ? "hard" : "soft") +
                       " problem: " + toString(s.status) + " after " +
                       std::to_string(s.iterations) + " iterations; ";
        continue;
      }
      p->has_last = true;
      p->last_x1 = p->point.x.segment<4>(p->layout.x(1, 0));
      const bool from_soft = p == &inst->soft;
      fillPlan(*p, *inst, r, d_safe, alpha, eps, eps_eff, out);
      // A soft solution whose slacks are all zero (to the constraint tolerance) satisfies the
      // hard constraints: with an exact penalty it is a solution of the hard problem, reached
      // through the better-conditioned elastic formulation.
      const bool hard_holds = !from_soft || out.max_slack <= c_.solver.constraint_tolerance;
      out.status = hard_holds ? PlanStatus::Solved : PlanStatus::SolvedSoft;
      if (from_soft) {
        // The hard problem's variables and rows are a prefix of the soft one's (slacks come
        // last, rows are the same): the next hard solve starts warm from this solution.
        Problem& h = inst->hard;
        const Eigen::Index n = h.layout.size();
        h.point.x = p->point.x.head(n);
        h.point.z_L = p->point.z_L.head(n);
        h.point.z_U = p->point.z_U.head(n);
        h.point.lambda = p->point.lambda;
        h.point.has_multipliers = true;
        h.has_last = true;
        h.last_x1 = p->last_x1;
        out.message += hard_holds ? "the L1-softened problem converged with zero slack"
                                  : "softened safety constraints converged, largest slack " +
                                        std::to_string(out.max_slack) + " m^2";
      } else {
        // A fresh soft solve after a hard success would start cold; keep it consistent.
        inst->soft.has_last = false;
        out.message = "converged (" + std::string(toString(s.status)) + ")";
      }
      return finish();
    }
  } catch (const std::exception& e) {
    out.message += std::string("internal error: ") + e.what() + "; ";
  } catch (...) {
    out.message += "internal error; ";
  }
  // Neither problem converged: brake.
  out.status = PlanStatus::Fallback;
  out.message += "braking plan";
  brakingPlan(c_, r.ego, out.controls, out.states);
  out.obstacles.clear();
  out.risk.clear();
  for (const ObstacleObservation& ob : r.obstacles) {
    ObstaclePrediction pred{ob.id, "constant_velocity", {}};
    for (int i = 1; i <= c_.horizon; ++i)
      pred.predicted.push_back(constantVelocityPosition(ob.state, i, c_.model.dt));
    out.obstacles.push_back(std::move(pred));
  }
  return finish();
}

}  // namespace

std::unique_ptr<Planner> makePlanner(PlannerKind kind, const PlannerConfig& config,
                                     std::shared_ptr<const FittedCkme> model) {
  return std::make_unique<MpcPlanner>(kind, config, std::move(model));
}

const char* toString(DrFormulation f) {
  return f == DrFormulation::Lifted ? "lifted" : "condensed";
}

const char* toString(DrWarmStart w) {
  switch (w) {
    case DrWarmStart::Cold:
      return "cold";
    case DrWarmStart::Primal:
      return "primal";
    case DrWarmStart::PrimalDual:
      return "primal_dual";
  }
  return "cold";
}

PlannerSuite::PlannerSuite(const PlannerConfig& config, std::shared_ptr<const FittedCkme> model)
    : config_(config), model_(std::move(model)) {
  planners_[PlannerKind::Nmpc] = makePlanner(PlannerKind::Nmpc, config_);
  if (model_) {
    planners_[PlannerKind::Cmpc] = makePlanner(PlannerKind::Cmpc, config_, model_);
    planners_[PlannerKind::Drcmpc] = makePlanner(PlannerKind::Drcmpc, config_, model_);
  }
}

PlanResponse PlannerSuite::plan(const PlanRequest& r) noexcept {
  auto refuse = [&](const std::string& message) {
    PlanResponse out;
    out.request_id = r.request_id;
    out.planner = r.planner;
    out.status = PlanStatus::Invalid;
    out.field = "planner";
    out.message = "planner: " + message;
    return out;
  };
  PlannerKind kind;
  try {
    kind = plannerKindFromName(r.planner);
  } catch (const std::exception& e) {
    return refuse(e.what());
  }
  auto it = planners_.find(kind);
  if (it == planners_.end())
    return refuse("'" + r.planner + "' needs a CKME model and none is loaded");
  return it->second->plan(r);
}

}  // namespace drcmpc
