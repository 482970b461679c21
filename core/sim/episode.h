#pragma once
// What a simulated episode records (the episode log's content, docs/episode-log.md): per step the
// time, every agent's true state, and the ego's plan request and response; then a summary.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/model/bicycle.h"
#include "core/planner/plan_types.h"

namespace drcmpc {

struct StepRecord {
  int k = 0;
  double t = 0.0;             // [s]
  std::vector<State> states;  // true states at t: the ego first, then the obstacles in order
  PlanRequest request;        // what the ego asked its planner (observed states)
  PlanResponse response;      // the planner's answer; controls[0] was applied
};

// A distance counts as a violation when it is below sqrt(d_safe) by more than this [m]: plans
// meet their constraints to the solver's tolerance (1e-8 on ||p - q||^2), so a constraint that
// is active at the solution lands a few nanometres either side of the threshold.
inline constexpr double kViolationTolerance = 1e-6;

struct EpisodeSummary {
  int steps = 0;
  std::vector<double> min_distance;  // per obstacle, over t = 0 .. steps Ts [m]
  // Per obstacle: the first time the distance fell below sqrt(d_safe) - kViolationTolerance.
  std::vector<std::optional<double>> first_violation_t;
  bool violation = false;               // any obstacle closer than sqrt(d_safe)
  std::map<std::string, int> statuses;  // ego plan statuses counted
  double solve_ms_median = 0.0, solve_ms_p90 = 0.0, solve_ms_max = 0.0;
  double iterations_median = 0.0;
  std::vector<State> final_states;  // at t = steps Ts, same order as StepRecord::states
};

struct Episode {
  std::string scenario;
  std::string planner;                 // nmpc | cmpc | drcmpc | non_reactive
  std::vector<std::string> agent_ids;  // "ego", then the obstacles' ids
  std::vector<std::string> behaviors;  // per obstacle
  std::optional<double> epsilon;       // DRCMPC radius asked for (none: the configuration's)
  bool epsilon_from_model = false;
  std::string model_name;  // empty when none was loaded
  int model_version = 0;
  std::uint64_t seed = 0;
  double dt = 0.1;
  double d_safe = 0.5;  // [m^2] the squared safety distance (the scenario field's name)
  std::vector<StepRecord> steps;
  EpisodeSummary summary;
};

// Distances, violation times and solve statistics of recorded steps (final_states appended).
EpisodeSummary summarizeEpisode(const std::vector<StepRecord>& steps,
                                const std::vector<State>& final_states,
                                double squared_safe_distance, double dt);

// The summary table drcmpc simulate and drcmpc-client drive print: scenario, planner and seed,
// per obstacle its behaviour, minimum distance and first violation, the statuses counted, solve
// times and iterations, and whether any violation occurred. Lines end with '\n'.
std::string episodeSummaryText(const Episode& e);

// The value below which a fraction q of the values lie (linear interpolation; 0 for none).
double quantile(std::vector<double> values, double q);

}  // namespace drcmpc
