#pragma once
// The runs of a study, their keys and seeds, and how shards split them.
//
//   key   "<scenario>.<setting>.<behaviour>.r<run, 3 digits>" or "...nominal", e.g.
//         "scenario1.drcmpc-e0.1.adversarial.r007": the episode log's file name, and the order
//         of every table (sorted as strings)
//   seed  splitmix64(study seed XOR fnv1a64("<scenario>#<run>")): run r of a scenario meets the
//         same initial obstacle states under every planner and behaviour (common random
//         numbers), and a run's seed never depends on which other runs exist
//   shard k/n (1 <= k <= n) takes the runs at positions k-1, k-1+n, ... of the sorted list:
//         a deterministic partition whose parts differ in size by at most one
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/sim/scenario.h"
#include "study/study_config.h"

namespace drcmpc {

inline constexpr int kNominalRun = -1;

struct RunSpec {
  std::string key;
  size_t scenario = 0;  // index into StudyConfig::scenarios
  PlannerSetting setting;
  ObstacleBehavior behavior = ObstacleBehavior::Neutral;
  int run = 0;  // 0.., or kNominalRun
  std::uint64_t seed = 0;
  bool nominal() const { return run == kNominalRun; }
};

std::uint64_t runSeed(std::uint64_t study_seed, const std::string& scenario_name, int run);

// Every run of the study, sorted by key.
std::vector<RunSpec> enumerateRuns(const StudyConfig& c);

// The scenario a run simulates: the nominal one as written, or a draw from its randomisation.
Scenario runScenario(const StudyConfig& c, const RunSpec& r);

struct Shard {
  int k = 1, n = 1;
  bool whole() const { return n == 1; }
};
// "k/n" with 1 <= k <= n <= 100000; throws std::invalid_argument naming --shard otherwise.
Shard parseShard(const std::string& text);
std::vector<RunSpec> shardRuns(const std::vector<RunSpec>& runs, const Shard& s);

}  // namespace drcmpc
