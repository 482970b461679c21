#pragma once
// Interaction data for the CKME (docs/problem.md section 7.2): episodes
// of the non-reactive ego among cooperative obstacles, over the data-generation cases
// (config/scenarios/data_case*.json), each case's initial conditions randomised per episode.
//
// Episode n runs case n mod (number of cases), drawn from a generator seeded with (seed, n):
// the data depend only on the options, not on the thread count or the order episodes finish in.
#include <cstdint>
#include <functional>
#include <vector>

#include "core/planner/planner_config.h"
#include "core/sim/scenario.h"
#include "io/episode_log.h"
#include "trainer/dataset.h"

namespace drcmpc {

struct DataGenerationOptions {
  std::vector<Scenario> cases;
  int episodes = 100;
  int steps = 0;  // per episode; 0: each case's own
  std::uint64_t seed = 1;
  // Worker processes (io/process_pool.h; the solver is not thread-safe); 0: one per core.
  int threads = 0;
};

struct GeneratedData {
  std::vector<EpisodeTrajectories> episodes;  // by episode index
  double wall_seconds = 0.0;
  int solver_fallbacks = 0;  // ego or obstacle plans that ended in the braking fallback
};

// progress(done, total) is called in this process as episodes finish. Call from a
// single-threaded process (the episodes run in forked workers).
GeneratedData generateInteractionData(const PlannerConfig& config,
                                      const DataGenerationOptions& options,
                                      const std::function<void(int, int)>& progress = {});

// One InteractionEpisode per (episode, obstacle): the CKME is per obstacle.
std::vector<InteractionEpisode> interactionEpisodes(const std::vector<EpisodeTrajectories>& data);

}  // namespace drcmpc
