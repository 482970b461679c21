#include "trainer/model_update.h"

#include <stdexcept>

namespace drcmpc {

PublishedModel trainAndPublish(ModelStore& store, const std::string& name,
                               const TrainConfig& config, const TrainingProgress& progress) {
  ModelStore::validateName(name);  // before minutes of work, not after
  TrainConfig c = config;
  c.name = name;
  PublishedModel out;
  out.outcome = trainModel(c, progress);
  out.version = store.publish(name, out.outcome.model, out.outcome.data_jsonl);
  out.outcome.model.version = out.version;
  if (progress) progress(1.0, "published");
  return out;
}

PublishedModel trainAndPublish(ModelStore& store, const std::string& name,
                               const nlohmann::json& config, const TrainingProgress& progress,
                               const std::string& base_dir) {
  return trainAndPublish(store, name, trainConfigFromJson(config, base_dir), progress);
}

PublishedModel updateModelWithEpisodes(ModelStore& store, const std::string& name,
                                       const std::vector<nlohmann::json>& records,
                                       const TrainingProgress& progress) {
  const std::vector<EpisodeTrajectories> added = trajectoriesFromRecords(records);
  if (added.empty()) throw FieldError("records", "contain no episode (no header record)");
  for (size_t n = 0; n < added.size(); ++n)
    if (added[n].states.empty() || added[n].states[0].size() < 2)
      throw FieldError("records", "episode " + std::to_string(n) + " has fewer than 2 steps");
  const int active = store.activeVersion(name);
  const CkmeModel current = store.load(name, active);
  const nlohmann::json metadata = nlohmann::json::parse(current.metadata_json, nullptr, false);
  if (metadata.is_discarded() || !metadata.contains("training"))
    throw std::invalid_argument("model '" + name + "' version " + std::to_string(active) +
                                " has no training configuration in its metadata: cannot refit");
  TrainConfig config = trainConfigFromJson(metadata["training"]);
  config.name = name;
  std::vector<EpisodeTrajectories> data =
      trajectoriesFromRecords(parseJsonLines(store.readData(name, active), "stored data").records);
  data.insert(data.end(), added.begin(), added.end());
  if (progress) progress(0.5, "fitting");
  PublishedModel out;
  out.outcome = fitOnData(config, std::move(data), progress);
  out.version = store.publish(name, out.outcome.model, out.outcome.data_jsonl);
  out.outcome.model.version = out.version;
  if (progress) progress(1.0, "published");
  return out;
}

}  // namespace drcmpc
