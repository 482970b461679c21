#include "trainer/training.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "io/fnv1a.h"
#include "trainer/data_generation.h"

namespace drcmpc {
namespace {

using nlohmann::json;

double seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

std::string creationTimeUtc() {
  std::time_t t = std::time(nullptr);
  if (const char* pinned = std::getenv("SOURCE_DATE_EPOCH"); pinned && *pinned)
    t = static_cast<std::time_t>(std::strtoll(pinned, nullptr, 10));
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

json stateArray(const State& x) { return {x[kPx], x[kPy], x[kTheta], x[kV]}; }

}  // namespace

std::string interactionDataJsonl(const std::vector<EpisodeTrajectories>& data) {
  std::string out;
  for (size_t n = 0; n < data.size(); ++n) {
    const EpisodeTrajectories& e = data[n];
    out += json{{"record", "header"},
                {"format", kEpisodeFormat},
                {"scenario", "interaction-" + std::to_string(n)},
                {"planner", "non_reactive"},
                {"agents", e.agent_ids}}
               .dump() +
           "\n";
    const size_t steps = e.states.empty() ? 0 : e.states[0].size();
    for (size_t k = 0; k < steps; ++k) {
      json states = json::object();
      for (size_t a = 0; a < e.agent_ids.size(); ++a)
        states[e.agent_ids[a]] = stateArray(e.states[a][k]);
      out += json{{"record", "step"}, {"k", k}, {"states", states}}.dump() + "\n";
    }
  }
  return out;
}

TrainingOutcome fitOnData(const TrainConfig& config, std::vector<EpisodeTrajectories> data,
                          const TrainingProgress& progress) {
  TrainingOutcome out;
  out.data = std::move(data);
  out.data_jsonl = interactionDataJsonl(out.data);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<InteractionEpisode> episodes = interactionEpisodes(out.data);
  out.model =
      fitCkmeModel(episodes, config.spec, config.fit, &out.report, [&](int done, int total) {
        if (progress) progress(0.5 + 0.5 * done / std::max(1, total), "fitting");
      });
  out.fit_seconds = seconds(start);
  out.model.name = config.name;
  json steps = json::array();
  for (const StepFitReport& r : out.report)
    steps.push_back(
        {{"i", r.i},
         {"pairs", r.pairs},
         {"test_pairs", r.test_pairs},
         {"input_length_scale", r.input_length_scale},
         {"output_length_scale", r.output_length_scale},
         {"mse_selected_m2", r.mse_selected},
         {"mse_random_median_m2",
          std::isfinite(r.mse_random_median) ? json(r.mse_random_median) : json(nullptr)},
         {"mse_constant_velocity_m2", r.mse_constant_velocity},
         {"epsilon", r.epsilon ? json(*r.epsilon) : json(nullptr)}});
  const json metadata = {{"training", toJson(config)},
                         {"seed", config.seed},
                         {"data",
                          {{"episodes", out.data.size()},
                           {"interaction_episodes", episodes.size()},
                           {"fnv1a64", fnv1a64Hex(out.data_jsonl)}}},
                         {"steps", steps},
                         {"created_utc", creationTimeUtc()},
                         {"program_version", DRCMPC_VERSION}};
  out.model.metadata_json = metadata.dump();
  return out;
}

TrainingOutcome trainModel(const TrainConfig& config, const TrainingProgress& progress) {
  DataGenerationOptions g;
  g.cases = config.cases;
  g.episodes = config.episodes;
  g.steps = config.steps;
  g.seed = config.seed;
  g.threads = config.threads;
  GeneratedData data = generateInteractionData(config.planner, g, [&](int done, int total) {
    if (progress) progress(0.5 * done / std::max(1, total), "generating data");
  });
  TrainingOutcome out = fitOnData(config, std::move(data.episodes), progress);
  out.generated_episodes = config.episodes;
  out.generate_seconds = data.wall_seconds;
  return out;
}

}  // namespace drcmpc
