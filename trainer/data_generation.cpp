#include "trainer/data_generation.h"

#include <atomic>
#include <chrono>
#include <mutex>
#include <random>
#include <stdexcept>
#include <thread>

#include "core/sim/simulator.h"

namespace drcmpc {

GeneratedData generateInteractionData(const PlannerConfig& config,
                                      const DataGenerationOptions& options,
                                      const std::function<void(int, int)>& progress) {
  if (options.cases.empty()) throw std::invalid_argument("data.scenarios: at least one case");
  if (options.episodes < 1) throw std::invalid_argument("data.episodes: must be >= 1");
  for (const Scenario& c : options.cases) c.validate();
  const auto start = std::chrono::steady_clock::now();
  GeneratedData out;
  out.episodes.resize(static_cast<size_t>(options.episodes));
  std::vector<int> fallbacks(out.episodes.size(), 0);
  int threads =
      options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(1, std::min(threads, options.episodes));

  std::atomic<int> next{0};
  std::mutex progress_mutex;
  int done = 0;
  std::exception_ptr failure;
  auto worker = [&]() {
    try {
      Simulator sim(config, nullptr);  // one per thread: planners are single-threaded
      EgoPolicy ego;
      ego.non_reactive = true;
      for (int n = next++; n < options.episodes && !failure; n = next++) {
        const Scenario& c = options.cases[static_cast<size_t>(n) % options.cases.size()];
        std::seed_seq seq{static_cast<std::uint32_t>(options.seed),
                          static_cast<std::uint32_t>(options.seed >> 32),
                          static_cast<std::uint32_t>(n)};
        std::mt19937_64 rng(seq);
        const Scenario s = sampleScenario(c, rng);
        SimulationOptions opt;
        opt.seed = rng();
        if (options.steps > 0) opt.steps = options.steps;
        int fb = 0;
        sim.on_step = [&](const StepRecord& r) { fb += r.response.status == PlanStatus::Fallback; };
        const Episode e = sim.run(s, ego, opt);
        EpisodeTrajectories t;
        t.agent_ids = e.agent_ids;
        t.states.resize(e.agent_ids.size());
        for (const StepRecord& r : e.steps)
          for (size_t a = 0; a < r.states.size(); ++a) t.states[a].push_back(r.states[a]);
        for (size_t a = 0; a < e.summary.final_states.size(); ++a)
          t.states[a].push_back(e.summary.final_states[a]);
        out.episodes[static_cast<size_t>(n)] = std::move(t);
        fallbacks[static_cast<size_t>(n)] = fb;
        if (progress) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          progress(++done, options.episodes);
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      if (!failure) failure = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  for (int f : fallbacks) out.solver_fallbacks += f;
  out.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

std::vector<InteractionEpisode> interactionEpisodes(const std::vector<EpisodeTrajectories>& data) {
  std::vector<InteractionEpisode> out;
  for (const EpisodeTrajectories& e : data)
    for (size_t a = 1; a < e.states.size(); ++a) out.push_back({e.states[0], e.states[a]});
  return out;
}

}  // namespace drcmpc
