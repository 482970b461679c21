#include "core/sim/simulator.h"

#include <algorithm>
#include <random>
#include <stdexcept>

namespace drcmpc {
namespace {

State observe(const State& x, const ObservationNoise& n, std::mt19937_64& rng) {
  if (!n.any()) return x;
  std::normal_distribution<double> g(0.0, 1.0);
  State y = x;
  y[kPx] += n.position * g(rng);
  y[kPy] += n.position * g(rng);
  y[kTheta] += n.heading * g(rng);
  y[kV] = std::max(0.0, y[kV] + n.speed * g(rng));
  return y;
}

// A plan's first control, or braking if the response carries none (it always does, but the
// simulator must not depend on it).
Control firstControl(const PlanResponse& r, const PlannerConfig& c, const State& x) {
  if (!r.controls.empty()) return r.controls.front();
  return Control(std::max(c.control_bounds.lo[kAccel], -x[kV] / c.model.dt), 0.0);
}

PlanResponse constantVelocityPlan(const PlanRequest& r, const PlannerConfig& c) {
  PlanResponse out;
  out.request_id = r.request_id;
  out.planner = r.planner;
  out.status = PlanStatus::Solved;
  out.solver_status = "none";
  out.states.push_back(r.ego);
  for (int k = 0; k < c.horizon; ++k) {
    out.controls.push_back(Control::Zero());
    out.states.push_back(c.model.step(out.states.back(), Control::Zero()));
  }
  return out;
}

bool sameSeatConfig(const PlannerConfig& a, const PlannerConfig& b) {
  return a.state_bounds.hi == b.state_bounds.hi && a.weights.Q_terminal == b.weights.Q_terminal;
}

// Keeps a state inside the configured box: Euler steps of a plan satisfy the bounds only to the
// solver's tolerance.
State clampToBox(const State& x, const StateBox& box) {
  return x.cwiseMax(box.lo).cwiseMin(box.hi);
}

}  // namespace

void setEgoDriver(EgoPolicy& ego, const std::string& name) {
  if (name == "non_reactive") {
    ego.non_reactive = true;
  } else if (name == "constant_velocity") {
    ego.constant_velocity = true;
  } else {
    try {
      ego.planner = plannerKindFromName(name);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string(e.what()) + " (or non_reactive, constant_velocity)");
    }
  }
}

PlannerConfig offlineConfig(PlannerConfig config, double deadline_s) {
  config.solver.max_cpu_time = deadline_s > 0.0 ? deadline_s : 1e9;
  return config;
}

Simulator::Simulator(PlannerConfig config, std::shared_ptr<const FittedCkme> model)
    : config_(std::move(config)), model_(std::move(model)) {
  ego_ = std::make_unique<PlannerSuite>(config_, model_);
}

Planner& Simulator::nonReactivePlanner(double lane_weight) {
  if (!non_reactive_ || non_reactive_weight_ != lane_weight) {
    PlannerConfig c = config_;
    c.weights.Q_terminal[kPy] = lane_weight;
    non_reactive_ = makePlanner(PlannerKind::Nmpc, c);
    non_reactive_weight_ = lane_weight;
  }
  return *non_reactive_;
}

Planner& Simulator::obstaclePlanner(size_t index, const ObstacleSpec& spec, const Scenario& s) {
  PlannerConfig c = config_;
  c.state_bounds.hi[kV] = std::min(c.state_bounds.hi[kV], spec.v_max);
  c.weights.Q_stage.setZero();
  c.weights.R1.setZero();
  c.weights.Q_terminal = Eigen::Vector4d(s.obstacle_mpc.goal_x, s.obstacle_mpc.goal_y, 0.0, 0.0);
  if (seats_.size() <= index) seats_.resize(index + 1);
  ObstacleSeat& seat = seats_[index];
  if (!seat.planner || !sameSeatConfig(seat.config, c)) {
    seat.config = c;
    seat.planner = makePlanner(PlannerKind::Nmpc, c);
  }
  return *seat.planner;
}

Episode Simulator::run(const Scenario& s, const EgoPolicy& ego, const SimulationOptions& opt) {
  s.validate();
  if (ego.non_reactive && ego.constant_velocity)
    throw std::invalid_argument("ego: non_reactive and constant_velocity exclude each other");
  const bool uses_planner = !ego.non_reactive && !ego.constant_velocity;
  const bool remote = static_cast<bool>(ego.plan_source);
  if (remote && !uses_planner)
    throw std::invalid_argument("ego: a plan source excludes non_reactive and constant_velocity");
  if (uses_planner && !remote && ego.planner != PlannerKind::Nmpc && !model_)
    throw std::invalid_argument(std::string("planner ") + toString(ego.planner) +
                                " needs a CKME model (--model)");
  const int steps = opt.steps.value_or(s.steps);
  if (steps < 1) throw std::invalid_argument("steps: must be >= 1");
  const size_t n_obs = s.obstacles.size();
  const double dt = config_.model.dt;

  Episode ep;
  ep.scenario = s.name;
  ep.planner = ego.non_reactive        ? "non_reactive"
               : ego.constant_velocity ? "constant_velocity"
                                       : toString(ego.planner);
  ep.agent_ids.push_back("ego");
  std::vector<ObstacleBehavior> behavior;
  for (const ObstacleSpec& o : s.obstacles) {
    ep.agent_ids.push_back(o.id);
    behavior.push_back(opt.behavior.value_or(o.behavior));
    ep.behaviors.push_back(toString(behavior.back()));
  }
  ep.epsilon = ego.epsilon;
  ep.epsilon_from_model = ego.epsilon_from_model;
  if (model_ && uses_planner && !remote && ego.planner != PlannerKind::Nmpc) {
    ep.model_name = model_->model().name;
    ep.model_version = model_->model().version;
  }
  ep.seed = opt.seed;
  ep.dt = dt;
  ep.d_safe = s.d_safe;

  // Every planner starts cold: episodes must not depend on what ran before.
  Planner* ego_nr = ego.non_reactive ? &nonReactivePlanner(opt.non_reactive_lane_weight) : nullptr;
  if (ego_nr) ego_nr->resetWarmStart();
  ego_->resetWarmStart();
  std::vector<Planner*> seats(n_obs, nullptr);
  for (size_t o = 0; o < n_obs; ++o)
    if (behavior[o] == ObstacleBehavior::Neutral || behavior[o] == ObstacleBehavior::Cooperative) {
      seats[o] = &obstaclePlanner(o, s.obstacles[o], s);
      seats[o]->resetWarmStart();
    }

  std::mt19937_64 rng(opt.seed);
  std::vector<State> x(n_obs + 1);
  x[0] = s.ego.initial;
  for (size_t o = 0; o < n_obs; ++o) x[o + 1] = s.obstacles[o].initial;
  std::vector<Control> u_prev(n_obs + 1, Control::Zero());

  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    StepRecord rec;
    rec.k = k;
    rec.t = t;
    rec.states = x;

    // The ego.
    PlanRequest& req = rec.request;
    req.request_id = s.name + "-" + std::to_string(k);
    req.planner = uses_planner ? toString(ego.planner) : ep.planner;
    req.ego = x[0];
    req.u_prev = u_prev[0];
    req.v_ref = s.ego.v_ref;
    if (ego.non_reactive) {
      double y_ref = s.ego.y_ref;
      for (const LaneChange& c : s.ego.lane_changes)
        if (t >= c.t) y_ref = c.y_ref;
      req.y_ref = y_ref;
    } else {
      for (size_t o = 0; o < n_obs; ++o)
        req.obstacles.push_back({s.obstacles[o].id, observe(x[o + 1], s.noise, rng)});
      req.epsilon = ego.epsilon;
      req.epsilon_from_model = ego.epsilon_from_model;
      req.d_safe = s.d_safe;
    }
    if (ego.constant_velocity)
      rec.response = constantVelocityPlan(req, config_);
    else if (remote)
      rec.response = ego.plan_source(req);
    else
      rec.response = ego_nr ? ego_nr->plan(req) : ego_->plan(req);
    // A remote planner names the model it used (the episode header's model).
    if (remote && ep.model_name.empty() && !rec.response.model_name.empty()) {
      ep.model_name = rec.response.model_name;
      ep.model_version = rec.response.model_version;
    }
    const Control u_ego = firstControl(rec.response, config_, x[0]);

    // The obstacles, on the states at t.
    std::vector<State> next(n_obs + 1);
    next[0] = clampToBox(config_.model.step(x[0], u_ego), config_.state_bounds);
    for (size_t o = 0; o < n_obs; ++o) {
      const ObstacleSpec& spec = s.obstacles[o];
      const State& xo = x[o + 1];
      switch (behavior[o]) {
        case ObstacleBehavior::ConstantVelocity:
          next[o + 1] = config_.model.step(xo, Control::Zero());
          break;
        case ObstacleBehavior::Adversarial: {
          State n = config_.model.step(xo, Control::Zero());  // lane and heading kept
          n[kV] = std::clamp(xo[kV] + 2.0 * (next[0][kV] - x[0][kV]), 0.0, spec.v_max);
          next[o + 1] = n;
          break;
        }
        case ObstacleBehavior::Neutral:
        case ObstacleBehavior::Cooperative: {
          PlanRequest oreq;
          oreq.request_id = spec.id + "-" + std::to_string(k);
          oreq.planner = "nmpc";
          oreq.ego = xo;
          oreq.u_prev = u_prev[o + 1];
          oreq.goal = spec.goal;
          oreq.d_safe = s.d_safe;
          if (behavior[o] == ObstacleBehavior::Cooperative)
            oreq.obstacles.push_back({"ego", observe(x[0], s.noise, rng)});
          const PlanResponse ores = seats[o]->plan(oreq);
          const PlannerConfig& oc = seats_[o].config;
          const Control uo = firstControl(ores, oc, xo);
          u_prev[o + 1] = uo;
          next[o + 1] = clampToBox(config_.model.step(xo, uo), oc.state_bounds);
          break;
        }
      }
    }
    u_prev[0] = u_ego;
    x = next;
    if (on_step) on_step(rec);
    ep.steps.push_back(std::move(rec));
  }
  ep.summary = summarizeEpisode(ep.steps, x, s.d_safe, dt);
  return ep;
}

}  // namespace drcmpc
