#pragma once
// The paper's tab:divergence: empirical MMD between the sets of obstacle trajectories that each
// pair of behaviours produces, per scenario (study/mmd.h for the estimator).
//
// Featurisation: one vector per run, every obstacle's displacement from its own start over the
// whole episode, flattened: [px_o(k) - px_o(0), py_o(k)] for k = 0..steps, o = 1..n_obs. The
// start's x is subtracted because it is drawn at random (N(10, 1)) and says nothing about the
// behaviour; y stays absolute (lanes are absolute).
//
// Sets: the Monte Carlo runs (not the nominal ones) of the configured planner settings
// (mmd.planners, NMPC by default), split by run index: half A = even, half B = odd. The pair
// (a, b) compares A of behaviour a with B of behaviour b, so that a behaviour against itself is
// two independent sets (disjoint seeds) and every entry has the same sample sizes.
// Bandwidth: the median heuristic l = sqrt(0.5 median ||x_i - x_j||^2) over all the scenario's
// vectors pooled, one kernel per scenario so that its entries compare.
#include <string>
#include <vector>

#include "study/mmd.h"
#include "study/run_row.h"
#include "study/study_config.h"

namespace drcmpc {

struct MmdRow {
  std::string scenario_label, scenario;
  std::string behavior_a, behavior_b;  // behaviour a's half A against behaviour b's half B
  MmdEstimate estimate;
  std::string planners;  // the settings whose runs entered, "+"-joined
};

Eigen::VectorXd trajectoryFeature(const RunRow& r);

// Rows for every scenario and pair a <= b of the study's behaviours (same pairs first). Pairs
// whose halves are empty (fewer than 2 runs) are left out.
std::vector<MmdRow> mmdTable(const StudyConfig& c, const std::vector<RunRow>& rows);

}  // namespace drcmpc
