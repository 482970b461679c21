#pragma once
// An independent oracle for plans (docs/testing.md): it recomputes, from the definitions in
// docs/problem.md, docs/robustness.md and docs/model-format.md and with no code of core/ (only the
// model file's data struct and the plain request/response structs are shared), what a `solved`
// plan promises (a `solved_soft` one: the same, its safety rows within its slack), and says
// whether the plan keeps the promise:
//
//   dynamics   its own forward-Euler bicycle re-simulates the controls from x(0): every returned
//              state within kDynamicsTolerance of the simulated one (per component)
//   bounds     every control and state x(1..N) within the configuration's boxes (py's widened to
//              include py(1), which x(0) alone fixes) to kBoundTolerance
//   predictions  constant velocity (NMPC) or the CKME mean recomputed from the model (own Gram,
//              own regularised solve, own context from the plan) equal the reported ones to
//              kPredictionTolerance
//   safety     NMPC, CMPC: ||p(i) - q_i||^2 >= d_safe - kPointSafetyTolerance at the oracle's own
//              prediction q_i. DRCMPC: the worst-case CVaR over the MMD ball (full Gram matrix of
//              the output kernel over the support, the centre recomputed from the CKME weights)
//              by the oracle's own primal method (worst_case.h): its primal value W_lo, a CVaR
//              attained by a distribution in the ball, must be <= kDrSafetyTolerance (the safety
//              promise). The planner measures its ball in truncated features (Phi Phi^T = K less
//              the dropped eigen-directions, docs/problem.md section 5.3), a ball that holds the
//              full one; over that ball, recomputed by the oracle's own eigendecomposition, the
//              reported bound `risk` must lie between the oracle's primal and dual values, and
//              the primal value there must be safe too:
//              risk >= W_lo - kDrBoundTolerance (the bound really bounds) and
//              risk <= W_up + kDrTightnessTolerance (it is the worst case it claims to be).
//
// The support: dr_support "samples" = the N_s CKME samples (+ the virtual residual-0 sample in
// the residual_cv form); "reachable" = those plus the reachable cells, which the oracle takes from
// the response's support report (PlanRequest::report_support) after checking them against its
// own reachable box (own interval arithmetic on the obstacle class's limits). Without a report
// the oracle checks the samples' part of the support only (a sub-support: still a lower bound).
#include <Eigen/Dense>
#include <map>
#include <string>
#include <vector>

#include "bicycle_oracle.h"
#include "ckme_oracle.h"
#include "core/planner/plan_types.h"  // PlanRequest, PlanResponse: read as plain data
#include "core/predict/ckme_model.h"  // the model file's data (io/model_json.h reads it)
#include "reachable_oracle.h"

namespace drcmpc::oracle {

// Tolerances (docs/testing.md says why each is what it is).
inline constexpr double kDynamicsTolerance = 1e-6;     // [state units] per component
inline constexpr double kBoundTolerance = 1e-6;        // [units of the bound]
inline constexpr double kPredictionTolerance = 1e-6;   // [m]
inline constexpr double kPointSafetyTolerance = 1e-6;  // [m^2]
inline constexpr double kDrSafetyTolerance = 1e-5;     // [m^2] on the primal worst-case CVaR
inline constexpr double kDrBoundTolerance = 1e-6;      // [m^2] reported bound >= primal - this
inline constexpr double kDrTightnessTolerance = 1e-6;  // [m^2] reported bound <= dual + this
inline constexpr double kSupportTolerance = 1e-9;      // [m] reported box and cells vs own box

// The part of a planner's configuration a plan's promise depends on (config_view.h fills it from
// a PlannerConfig by reading its fields).
struct OracleConfig {
  int horizon = 8;
  double dt = 0.1, wheelbase = 2.5;
  Eigen::Vector4d state_lo{-1e19, 0.0, 0.0, 0.0}, state_hi{1e19, 2.0, 6.283185307179586, 15.0};
  Eigen::Vector2d control_lo{-4.0, -0.5}, control_hi{4.0, 0.5};
  double d_safe = 0.5, alpha = 0.1, epsilon = 0.1;  // defaults when the request has none
  bool centre_distribution = true;                  // dr_centre "distribution" (else "embedding")
  bool support_reachable = true;                    // dr_support "reachable" (else "samples")
  double grid_spacing = 0.25, grid_window = 0.5;    // dr_support_grid [m]
  bool cell_losses = true, grid_margin = false;
  // The features the planner measures its ball in (features.rel_tol, features.max_rank; a support
  // with cells keeps at least 20 directions, docs/robustness.md).
  double feature_rel_tol = 1e-4;
  int feature_max_rank = 12;
  std::map<std::string, ClassLimits> classes;
  std::string default_class = "car";
};

// One DR step's recomputation, for reports and tests.
struct DrStepCheck {
  int obstacle = 0, step = 0;
  double radius = 0.0;                                // the ball's radius the oracle used
  double primal = 0.0;                                // W_lo over the full kernel's ball
  double dual = 0.0;                                  // W's upper bound over the full kernel's ball
  double primal_features = 0.0, dual_features = 0.0;  // the same over the features' ball
  double reported = 0.0;                              // the response's risk
  int support_points = 0;                             // m
  bool cells_checked = false;
  int iterations = 0;  // the worst case's projected-gradient iterations
};

struct OracleVerdict {
  bool ok = true;
  std::string why;  // the first failure: what, where, by how much
  int obstacles = 0;
  std::vector<DrStepCheck> dr;
  // The oracle's own predictions p_obs(1..N) per obstacle (CKME mean or constant velocity).
  std::vector<std::vector<Eigen::Vector2d>> predicted;
};

// The statuses whose plans promise what the oracle checks: solved and solved_soft (fallback and
// invalid answers promise nothing it can check).
inline bool oracleChecks(PlanStatus s) {
  return s == PlanStatus::Solved || s == PlanStatus::SolvedSoft;
}

// Checks a response with status `solved` (or `solved_soft`: the safety rows within its max_slack,
// the DR bounds within max_slack / alpha, everything else as for solved) against its request.
// model: null for NMPC.
OracleVerdict checkSolvedPlan(const CkmeModel* model, const PlanRequest& request,
                              const OracleConfig& config, const PlanResponse& response);
// Loads the model file (io/model_json.h) first.
OracleVerdict checkSolvedPlan(const std::string& model_file, const PlanRequest& request,
                              const OracleConfig& config, const PlanResponse& response);
// The same check without counting it in the tally (for tests that hand the oracle a plan they
// broke on purpose).
OracleVerdict inspectPlan(const CkmeModel* model, const PlanRequest& request,
                          const OracleConfig& config, const PlanResponse& response);

// Process-wide tally of checkSolvedPlan's verdicts, by planner and by obstacle count (capped at 4+).
struct OracleTally {
  long checked = 0, failed = 0;
  long soft = 0;  // of the checked, how many were solved_soft
  std::map<std::string, long> by_planner;
  std::map<int, long> by_obstacles;
  std::string firstFailure;
};
OracleTally oracleTally();
// "oracle: N solved plans checked (S of them solved_soft), M failed (nmpc 10, ...; obstacles 0:
// 3, ...)".
std::string oracleSummary();
// Appends this process's tally, as one line, to the file DRCMPC_ORACLE_LEDGER names (nothing when
// it is unset or nothing was checked): the test binaries and drcmpc-oracle-check each add theirs,
// and scripts/test.sh prints the whole suite's count after ctest's summary. One short write(2)
// with O_APPEND, so that on a local file system the lines of tests running in parallel do not
// interleave (the build directory is local; NFS does not keep that promise). The line:
// PROGRAM <tab> CHECKED <tab> FAILED <tab> SOLVED_SOFT <tab> planner:n,... <tab> obstacles:n,...
// (obstacles 4 = 4+).
void appendTallyToLedger(const std::string& program);

}  // namespace drcmpc::oracle
