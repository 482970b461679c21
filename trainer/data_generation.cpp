#include "trainer/data_generation.h"

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>

#include "core/sim/simulator.h"
#include "io/process_pool.h"

namespace drcmpc {
namespace {

nlohmann::json stateJson(const State& x) { return {x[kPx], x[kPy], x[kTheta], x[kV]}; }

}  // namespace

GeneratedData generateInteractionData(const PlannerConfig& config,
                                      const DataGenerationOptions& options,
                                      const std::function<void(int, int)>& progress) {
  if (options.cases.empty()) throw std::invalid_argument("data.scenarios: at least one case");
  if (options.episodes < 1) throw std::invalid_argument("data.episodes: must be >= 1");
  for (const Scenario& c : options.cases) c.validate();
  const auto start = std::chrono::steady_clock::now();
  const int workers = options.threads > 0 ? options.threads : coreCount();

  // Built lazily in each worker process (after the fork) and reused for its episodes.
  std::unique_ptr<Simulator> sim;
  auto episode = [&](int n) -> std::string {
    if (!sim) sim = std::make_unique<Simulator>(offlineConfig(config), nullptr);
    const Scenario& c = options.cases[static_cast<size_t>(n) % options.cases.size()];
    std::seed_seq seq{static_cast<std::uint32_t>(options.seed),
                      static_cast<std::uint32_t>(options.seed >> 32),
                      static_cast<std::uint32_t>(n)};
    std::mt19937_64 rng(seq);
    const Scenario s = sampleScenario(c, rng);
    SimulationOptions opt;
    opt.seed = rng();
    if (options.steps > 0) opt.steps = options.steps;
    int fallbacks = 0;
    sim->on_step = [&](const StepRecord& r) {
      fallbacks += r.response.status == PlanStatus::Fallback;
    };
    EgoPolicy ego;
    ego.non_reactive = true;
    const Episode e = sim->run(s, ego, opt);
    nlohmann::json states = nlohmann::json::array();
    for (size_t a = 0; a < e.agent_ids.size(); ++a) {
      nlohmann::json traj = nlohmann::json::array();
      for (const StepRecord& r : e.steps) traj.push_back(stateJson(r.states[a]));
      traj.push_back(stateJson(e.summary.final_states[a]));
      states.push_back(traj);
    }
    // Shortest round-trip doubles: the parent reads back exactly what the child computed.
    return nlohmann::json{{"agents", e.agent_ids}, {"states", states}, {"fallbacks", fallbacks}}
        .dump();
  };
  const std::vector<std::string> results = forkMap(options.episodes, workers, episode, progress);

  GeneratedData out;
  for (const std::string& text : results) {
    const nlohmann::json j = nlohmann::json::parse(text);
    EpisodeTrajectories t;
    t.agent_ids = j["agents"].get<std::vector<std::string>>();
    for (const nlohmann::json& traj : j["states"]) {
      std::vector<State> xs;
      for (const nlohmann::json& x : traj) xs.emplace_back(x[0], x[1], x[2], x[3]);
      t.states.push_back(std::move(xs));
    }
    out.solver_fallbacks += j["fallbacks"].get<int>();
    out.episodes.push_back(std::move(t));
  }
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
