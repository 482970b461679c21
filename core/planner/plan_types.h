#pragma once
// A plan request and its response: the same fields as the JSON API (docs/api.md) and, later, the
// DDS types. Units: SI, angles in rad.
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

#include "core/model/bicycle.h"

namespace drcmpc {

struct ObstacleObservation {
  std::string id;
  State state = State::Zero();  // [px, py, theta, v] as observed now
  // The declared class whose physical limits bound where the obstacle can be (the reachable
  // support, PlannerConfig::obstacle_classes); empty: the configuration's default class.
  std::string obstacle_class{};
};

struct PlanRequest {
  std::string request_id;
  std::string planner = "nmpc";  // nmpc | cmpc | drcmpc
  State ego = State::Zero();
  Control u_prev = Control::Zero();
  std::vector<ObstacleObservation> obstacles;
  std::optional<double> v_ref;  // [m/s]; configuration default when absent
  std::optional<double> y_ref;  // [m] lateral target; configuration default when absent
  // [m] terminal position target (x_ref's px and py): the obstacle MPCs of the simulator drive to
  // a destination. The weights on it are the configuration's Q_terminal (0 for the ego's default).
  std::optional<Eigen::Vector2d> goal;
  std::optional<double> epsilon;    // MMD radius; configuration default when absent
  bool epsilon_from_model = false;  // "epsilon": "model": the model's per-step values
  std::optional<double> alpha;      // CVaR level in (0, 1)
  std::optional<double> d_safe;     // [m^2] squared safety distance
  // DRCMPC: also return each obstacle's support per step (ObstaclePrediction::support). Off by
  // default: at N_s = 64 it is about 30 KB per obstacle and plan.
  bool report_support = false;
};

enum class PlanStatus { Solved, SolvedSoft, Fallback, Invalid };
const char* toString(PlanStatus s);

// The support of one step's DR row as the planner used it (PlanRequest::report_support).
struct StepSupport {
  std::vector<Eigen::Vector2d> samples;  // the CKME's sample positions p_hat_j(i) [m]
  // The ball's centre: a probability distribution on the support, its first entries on the
  // samples (the CKME embedding's own signed weights under dr_centre "embedding").
  std::vector<double> weights;
  // The reachable support: the obstacle's reachable box R_i and the cells' centres (empty on the
  // samples' support).
  bool has_box = false;
  Eigen::Vector2d box_lo = Eigen::Vector2d::Zero(), box_hi = Eigen::Vector2d::Zero();  // [m]
  std::vector<Eigen::Vector2d> cells;                                                  // [m]
};

struct ObstaclePrediction {
  std::string id;
  std::string predictor;                   // constant_velocity | ckme
  std::vector<Eigen::Vector2d> predicted;  // p_obs(1..N) [m]
  std::vector<StepSupport> support;        // per step, when asked (PlanRequest::report_support)
};

// One solve (or the braking plan) that plan() tried, in the order tried
// (core/planner/solve_ladder.h).
struct PlanAttempt {
  // cold | warm | warm_retry | widened_radius | widened_radius_cold | soft | soft_warm |
  // soft_widened_radius | soft_widened_radius_cold | braking
  std::string kind;
  std::string status;  // "ok" (its plan was returned), "rejected: <why>" (converged, but the plan
                       // check failed), or Ipopt's status when the next attempt took over
  int iterations = 0;  // Ipopt iterations of this attempt
  double ms = 0.0;     // wall time of this attempt
  // Trial points at which a safety row could not be evaluated (reported to Ipopt as evaluation
  // errors, so that it shortened its step).
  int evaluation_errors = 0;
};

// Why a plan fell back to braking (PlanStatus::Fallback), apart from the free-text message.
enum class FallbackCause {
  None,           // the plan did not fall back
  NotConverged,   // the last rung's solve ended without convergence (Ipopt's status in message)
  CheckRejected,  // the last rung converged, but the plan check refused its plan
  InternalError,  // an exception inside the planner (the message says which)
  WorkerLost,     // the service's planner process died or answered garbage
  Deadline,       // the last rung's solve hit the per-solve deadline (max_cpu_time)
};
// "" for None, else not_converged | check_rejected | internal_error | worker_lost | deadline.
const char* toString(FallbackCause c);
// The inverse of toString (std::invalid_argument for an unknown name; "" gives None).
FallbackCause fallbackCauseFromName(const std::string& name);

// What a plan is: everything read out of a solution (or written by the braking plan). One
// assignment (PlanResponse::clearSolution) resets all of it, so that a response never carries a
// field of a plan it no longer holds.
struct PlanSolution {
  std::vector<Control> controls;  // u(0..N-1)
  std::vector<State> states;      // x(0..N); x(0) is the request's state
  std::vector<ObstaclePrediction> obstacles;
  // DRCMPC: certified DR-CVaR bound per obstacle and step at the returned positions
  // (<= 0: the constraint holds; -inf: the ball holds no distribution, vacuous).
  std::vector<std::vector<double>> risk;
  std::vector<double> epsilon;  // the requested radii per step (DRCMPC)
  // The radii the constraint and its certificate used, per obstacle and step: the requested ones
  // plus the MMD distance from the CKME embedding to the nearest distribution (unless
  // dr_radius_reaches_distributions is off).
  std::vector<std::vector<double>> epsilon_effective;
  // DRCMPC: the ambiguity set's support ("samples" or "reachable", PlannerConfig::dr_support) and,
  // for "reachable", per obstacle and step the radius the certificate adds to epsilon_effective
  // for its grid of reachable cells (core/risk/reachable_support.h); risk is on that support.
  std::string dr_support;
  std::vector<std::vector<double>> dr_support_margin;
  // DRCMPC, the dial's range per obstacle and step (docs/robustness.md): the saturation radius
  // (the smallest epsilon at which the worst-case CVaR equals the largest support loss, so larger
  // radii change nothing) and the MMD distance from the CKME embedding to the nearest probability
  // distribution on the support.
  std::vector<std::vector<double>> saturation_radius;
  std::vector<std::vector<double>> distance_to_distributions;
  // DRCMPC: the ball's centre ("distribution": a probability distribution made from the CKME
  // weights; "embedding": the CKME embedding itself, the paper's) and the length scale [m] of the
  // kernel that measures the ball (the MMD's geometry).
  std::string dr_centre;
  double dr_kernel_length = 0.0;
  double cost = 0.0;       // tracking cost of the returned plan
  double max_slack = 0.0;  // solved_soft: largest L1 slack [m^2]
};

struct PlanResponse : PlanSolution {
  std::string request_id;
  PlanStatus status = PlanStatus::Invalid;
  std::string message;
  FallbackCause fallback_cause = FallbackCause::None;  // set exactly when status is fallback
  std::string field;  // for invalid requests: the offending field (e.g. "obstacles[1].v")
  std::string planner;
  std::string model_name;  // empty for NMPC
  int model_version = 0;
  int iterations = 0;         // Ipopt iterations, all attempts
  double solve_ms = 0.0;      // wall time of plan()
  std::string solver_status;  // the last Ipopt attempt's status
  bool warm_started = false;
  std::vector<PlanAttempt> attempts;  // every attempt, in order; iterations sum to `iterations`

  PlanSolution& solution() { return *this; }
  const PlanSolution& solution() const { return *this; }
  void clearSolution() { solution() = PlanSolution{}; }
};

}  // namespace drcmpc
