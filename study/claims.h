#pragma once
// The claims of docs/problem.md section 8, each judged from a study's rows and MMD table (not put
// in by hand). A claim is split into parts that can each be checked; each part holds, does not
// hold, or is not evaluated (the study lacks the runs it needs). The criteria, and the
// thresholds that turn words like "barely" into numbers, are stated here and in docs/study.md:
//
// 1 Scenario I ("I"), nominal runs (the scenario's own initial states, its figure behaviour):
//   1a NMPC collides                 NMPC's run has a violation
//   1b CMPC barely avoids            no violation, and min distance - sqrt(d_safe) < kBarelyMargin
//   1c DRCMPC avoids with the        no violation, and its min distance exceeds NMPC's and CMPC's
//      largest margin                (DRCMPC at the figure epsilon)
//   1d ... and starts its lane       its lane_change_t (study/run_row.h) is earlier than NMPC's
//      change earliest               and CMPC's (a planner that never leaves its lane: +inf)
// 2 Scenario II ("II"), nominal runs: 2a NMPC collides; 2b DRCMPC (figure epsilon) does not.
// 3 Monte Carlo runs; per run the closest obstacle's min distance:
//   3a grows with epsilon            in every (scenario, behaviour) group: the Spearman
//                                    correlation of epsilon and the group's median is >=
//                                    kRankCorrelation and the median at the largest epsilon
//                                    exceeds the one at the smallest; over the main sweep's
//                                    and the dial's epsilons (StudyConfig::sweepEpsilons), the
//                                    medians over the runs every epsilon has (commonRuns)
//   3b NMPC hovers around the        per scenario, NMPC's median over all behaviours is within
//      threshold                     kHoverBand of sqrt(d_safe)
//   3c CMPC slightly above it        per scenario, CMPC's median is above sqrt(d_safe) and NMPC's
//                                    median, by at most kSlightlyAbove above sqrt(d_safe)
// 4 MMD: per scenario, the smallest different-behaviour MMD (biased) is at least kFarRatio
//   times the largest same-behaviour MMD.
// 5 Computation, per-step solve times pooled over the Monte Carlo runs of each setting:
//   5a DRCMPC costs more             per scenario, every epsilon's median > NMPC's and CMPC's
//   5b ... growing with epsilon      per scenario, Spearman(epsilon, median) >= kRankCorrelation
//   5c ... roughly linearly in N_s   the N_s sweep's medians fit a line with R^2 >= kLinearR2 and
//                                    a positive slope (not evaluated without a sweep; bench/
//                                    plan_bench measures it, docs/benchmarks.md)
// 6 The robust planner's goals (docs/robustness.md), Monte Carlo runs:
//   6a calibrated radius             DRCMPC at epsilon "model" has no violation in any neutral or
//                                    cooperative (scenario, behaviour) cell, and fewer than NMPC
//                                    in every adversarial one
//   6b it still gets past            in Scenario I, every DRCMPC run (any radius) gets ahead of
//                                    the obstacle at some step (none stays behind it throughout)
// Claims 1-3 and 6 are judged once per DR support when a study runs more than the samples'. Runs
// are picked by their planner setting (RunRow::setting compared with ==), never by its name.
#include <optional>
#include <string>
#include <vector>

#include "study/mmd_table.h"
#include "study/run_row.h"
#include "study/study_config.h"

namespace drcmpc {

inline constexpr double kBarelyMargin = 0.3;     // [m]
inline constexpr double kHoverBand = 0.15;       // [m]
inline constexpr double kSlightlyAbove = 0.3;    // [m]
inline constexpr double kRankCorrelation = 0.8;  // e.g. 5 points with one adjacent swap: 0.9
inline constexpr double kFarRatio = 10.0;        // "far": an order of magnitude
inline constexpr double kLinearR2 = 0.9;

enum class Verdict { Holds, DoesNotHold, NotEvaluated };
const char* toString(Verdict v);

struct ClaimResult {
  std::string id;     // "1a"
  std::string claim;  // the words of docs/problem.md section 8
  std::string evidence;
  Verdict verdict = Verdict::NotEvaluated;
  // The dial's claims only: the line (DialLine::title) and the epsilon they are judged at (none:
  // over the whole line).
  std::string line;
  std::optional<double> epsilon;
};

std::vector<ClaimResult> evaluateClaims(const StudyConfig& c, const std::vector<RunRow>& rows,
                                        const std::vector<MmdRow>& mmd);

// A line of the dial: DRCMPC with one model, planner configuration and support, across the
// dial's epsilons (StudyConfig::dial).
struct DialLine {
  std::string model;    // "" : the study's model
  std::string variant;  // "" : the study's planner configuration
  DrSupport support = DrSupport::Samples;
  std::string title() const;  // "samples, study model", "reachable, model ns64, embedding"
  PlannerSetting at(double epsilon) const;
};
std::vector<DialLine> dialLines(const StudyConfig& c);
// The Monte Carlo runs every setting of a sweep has (the smallest runsOf): claim 3a and the dial
// figure compare epsilons over runs 0 .. commonRuns - 1 only, the same initial states for all.
int commonRuns(const StudyConfig& c, const std::vector<PlannerSetting>& sweep);

// The claims per dial setting (docs/study.md, "The dial"), each with its line and epsilon:
//   3a per line      over the dial's epsilons, as claim 3a (every (scenario, behaviour) group)
//   S  per line      the largest epsilon exceeds the median over the line's Monte Carlo runs of
//                    the saturation radius the responses report (RunRow::saturation_radius_median;
//                    not evaluated when they report none)
//   1c per epsilon   the setting's nominal Scenario I run: no violation, a larger minimum distance
//                    than NMPC's and CMPC's nominal runs
//   6b per epsilon   no Monte Carlo run of the setting in Scenario I stays behind the obstacle
//   V  per epsilon   no violation in any neutral or cooperative (scenario, behaviour) cell
// A cell the main sweep also runs is judged on the main sweep's runs (they are that cell's).
std::vector<ClaimResult> evaluateDialClaims(const StudyConfig& c, const std::vector<RunRow>& rows);

}  // namespace drcmpc
