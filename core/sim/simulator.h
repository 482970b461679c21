#pragma once
// The closed-loop simulator (docs/problem.md sections 6-7). Each step, every agent acts on its view
// of the others at time t (true states plus optional Gaussian noise); then all move by the
// bicycle model to t + Ts:
//   ego          its planner's first control (or, non-reactive, an NMPC with no obstacles that
//                follows the lane-change schedule)
//   neutral      an NMPC from its own seat with no obstacles, driving to its goal
//   cooperative  the same, with the ego as a constant-velocity obstacle
//   adversarial  lane and heading kept, v(t+1) = clip(v(t) + 2 (v_ego(t+1) - v_ego(t)), 0, v_max)
//                (uses the ego's true speeds: the law is defined on them)
//   constant_velocity  speed and heading kept
// The planners (their NLPs) are built once per Simulator and reused across episodes; a Simulator
// is for one thread. The ego's plans may instead come from outside (EgoPolicy::plan_source, e.g.
// the planning service for drcmpc-client drive); the world around it runs exactly the same.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include "core/planner/planner.h"
#include "core/sim/episode.h"
#include "core/sim/scenario.h"

namespace drcmpc {

// The ego's planner when it is not this Simulator's own: given the request the simulator built
// for the step (exactly what its own planner would get), returns the plan; controls[0] is
// applied, and the response is recorded as it is (any status, solver failures included). An
// exception ends the episode: run() lets it through.
using EgoPlanSource = std::function<PlanResponse(const PlanRequest&)>;

struct EgoPolicy {
  bool non_reactive = false;  // data generation's ego (docs/problem.md section 7.2)
  // An ego that keeps its speed and heading (u = 0): a reference for tests and studies. Its
  // "response" is the constant-velocity rollout, status solved, planner "constant_velocity".
  bool constant_velocity = false;
  PlannerKind planner = PlannerKind::Nmpc;
  std::optional<double> epsilon;  // DRCMPC radius (none: the configuration's)
  bool epsilon_from_model = false;
  // Set: the ego's plans of `planner` come from here instead of the local planners, and no local
  // model is needed for CMPC or DRCMPC (the episode's model is the one the responses name).
  // Excludes non_reactive and constant_velocity.
  EgoPlanSource plan_source;
};

// The ego's driver by name: nmpc | cmpc | drcmpc (that planner), non_reactive or
// constant_velocity. Throws std::invalid_argument naming the choices for any other name.
void setEgoDriver(EgoPolicy& ego, const std::string& name);

struct SimulationOptions {
  std::optional<int> steps;                  // default: the scenario's
  std::optional<ObstacleBehavior> behavior;  // overrides every obstacle's own
  std::uint64_t seed = 1;                    // observation noise
  double non_reactive_lane_weight = 1.0;     // non-reactive ego: terminal weight on py - y_ref
};

// The configuration for offline simulation (drcmpc simulate, the study, data generation): the
// solve deadline off (Ipopt's max_cpu_time is wall-clock, core/solver/ipopt_solver.cpp), so that
// outcomes depend only on the seed and not on how loaded the machine is; max_iter still bounds
// every solve. deadline_s > 0 keeps a deadline of that many seconds instead (a real-time run).
PlannerConfig offlineConfig(PlannerConfig config, double deadline_s = 0.0);

class Simulator {
 public:
  // config: the ego planners' configuration (the obstacles' MPCs derive theirs from it: same
  // model, horizon, input bounds and R2). model: for CMPC and DRCMPC; may be null otherwise.
  Simulator(PlannerConfig config, std::shared_ptr<const FittedCkme> model);

  // Runs one episode of s as given (call sampleScenario first for a randomised one). Throws
  // std::invalid_argument if s is invalid or the policy needs a model there is none of.
  Episode run(const Scenario& s, const EgoPolicy& ego, const SimulationOptions& opt);

  // Called after every step (e.g. to stream the log or show progress).
  std::function<void(const StepRecord&)> on_step;

 private:
  Planner& obstaclePlanner(size_t index, const ObstacleSpec& spec, const Scenario& s);
  Planner& nonReactivePlanner(double lane_weight);

  PlannerConfig config_;
  std::shared_ptr<const FittedCkme> model_;
  std::unique_ptr<PlannerSuite> ego_;
  std::unique_ptr<Planner> non_reactive_;
  double non_reactive_weight_ = -1.0;
  struct ObstacleSeat {
    PlannerConfig config;
    std::unique_ptr<Planner> planner;
  };
  std::vector<ObstacleSeat> seats_;
};

}  // namespace drcmpc
