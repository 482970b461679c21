#pragma once
// One run's row of the study summary (summary.csv, summary.json, rows/<key>.json): what ran and
// what happened, computed from the run's episode log alone, so that a row recomputed from a log
// on resume is the row the run wrote.
//
//   min_distance_m     per obstacle, min over t = 0..steps Ts of ||p_ego - p_obs|| (the log's
//                      summary record; the simulator's definition, core/sim/episode.h)
//   violation          some distance below sqrt(d_safe) (by more than kViolationTolerance)
//   lane_change_t_s    the first time the ego's |py - py(0)| reaches kLaneChangeOffset,
//                      interpolated linearly between steps (none if it never does): when the
//                      ego starts to move out of its lane (claim 1 compares it between planners)
//   deadline_steps     steps whose last solver attempt ended at the solver's deadline: their
//                      outcome depends on the machine's speed, not only on the seed
//   saturation_radius_median, distance_to_distributions_median
//                      the medians over the run's steps and obstacles of what DRCMPC's responses
//                      report under these names (the smallest epsilon past which the worst case
//                      is the largest support loss; the distance from the CKME embedding to the
//                      nearest distribution), wherever in the response they are; none when the
//                      responses do not report them (NMPC, CMPC, a planner without the fields)
// Detail fields (rows/ only, not in summary.*): per-step solve times and iterations for the
// report's box plots, and the agents' paths for the MMD table.
#include <Eigen/Dense>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/model/bicycle.h"
#include "study/run_plan.h"
#include "study/study_config.h"

namespace drcmpc {

inline constexpr double kLaneChangeOffset = 0.05;  // [m]

struct RunRow {
  std::string key;
  std::string scenario_label, scenario, behavior;
  // What ran: the run spec's planner setting (planner, epsilon or the model's radius, DR support,
  // the N_s sweep's N_s). Rows are selected by it; setting.name() is only the label and key part.
  PlannerSetting setting;
  std::optional<int> n_s;  // the CKME model's N_s (none for NMPC)
  int run = 0;             // kNominalRun for the nominal run
  std::uint64_t seed = 0;
  double d_safe = 0.5;  // [m^2]

  bool failed = false;
  std::string error;
  int steps = 0;
  std::vector<std::string> obstacle_ids;
  State ego_initial = State::Zero();
  std::vector<State> obstacle_initial;
  std::vector<double> min_distance;  // [m] per obstacle
  std::vector<std::optional<double>> first_violation_t;
  std::optional<double> min_distance_any;  // [m] the closest obstacle's
  bool violation = false;
  std::optional<double> lane_change_t;  // [s]
  double solve_ms_median = 0.0, solve_ms_p90 = 0.0, solve_ms_max = 0.0;
  double iterations_median = 0.0;
  std::map<std::string, int> statuses;
  int deadline_steps = 0;
  std::optional<double> saturation_radius_median, distance_to_distributions_median;

  std::vector<double> solve_ms_steps;
  std::vector<int> iterations_steps;
  std::vector<Eigen::Vector2d> ego_path;                     // k = 0..steps
  std::vector<std::vector<Eigen::Vector2d>> obstacle_paths;  // [obstacle][k]

  bool nominal() const { return run == kNominalRun; }
  bool nsSweep() const { return setting.ns.has_value(); }  // a fixture model of that N_s
};

// The row of a run from its log's records (header, steps, summary). model_ns: the N_s of the
// model CMPC/DRCMPC used. Throws FieldError when the log lacks a record or field it needs.
RunRow runRowFromLog(const RunSpec& spec, const StudyConfig& c, std::optional<int> model_ns,
                     const std::vector<nlohmann::json>& records);
// Every number a response reports under `key`, at any depth (a number, or an array of numbers,
// as the value of an object member named key), in the order the JSON's members iterate.
std::vector<double> reportedValues(const nlohmann::json& response, const std::string& key);

// A run that threw: recorded, not fatal.
RunRow failedRunRow(const RunSpec& spec, const StudyConfig& c, std::optional<int> model_ns,
                    const std::string& error);

// detail: also the per-step and path fields (rows/<key>.json). The setting is written as its
// name, planner, epsilon and ns_sweep (the formats docs/study.md describes).
nlohmann::json toJson(const RunRow& r, bool detail);
// The row toJson wrote for spec's run: its setting is the spec's (the run its key names), not read
// back from the names. Throws FieldError naming the field (row.key when j is another run's row).
RunRow runRowFromJson(const nlohmann::json& j, const RunSpec& spec);

}  // namespace drcmpc
