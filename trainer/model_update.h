#pragma once
// Training jobs against a model store, as the service and `drcmpc train` run them:
//   trainAndPublish          a configuration -> new data -> fit -> a new version
//   updateModelWithEpisodes  the active version's data plus new interaction (episode-log
//                            records) -> refit with the active version's own configuration ->
//                            a new version
// Both publish atomically and activate the new version (io/model_store.h): a job that fails or
// is killed leaves the previous version active.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/model_store.h"
#include "trainer/training.h"

namespace drcmpc {

struct PublishedModel {
  int version = 0;
  TrainingOutcome outcome;
};

PublishedModel trainAndPublish(ModelStore& store, const std::string& name,
                               const TrainConfig& config, const TrainingProgress& progress = {});
// The configuration as JSON (a service request body); base_dir resolves scenario paths.
PublishedModel trainAndPublish(ModelStore& store, const std::string& name,
                               const nlohmann::json& config, const TrainingProgress& progress = {},
                               const std::string& base_dir = ".");

// records: episode-log records (header, step, summary; other kinds are ignored). Throws
// FieldError naming the record for malformed ones, StoreError for an unknown model, and
// std::invalid_argument when the active version carries no training configuration.
PublishedModel updateModelWithEpisodes(ModelStore& store, const std::string& name,
                                       const std::vector<nlohmann::json>& records,
                                       const TrainingProgress& progress = {});

}  // namespace drcmpc
