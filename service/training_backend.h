#pragma once
// What a training job does, behind one seam so the job system, the HTTP API and their tests do
// not depend on the trainer. Today's backend refits the fixture model (trainer/fixture_model.h);
// the trainer's trainAndPublish / updateModelWithEpisodes (trainer/model_update.h) take its
// place when they land, with the same signatures.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/model_store.h"
#include "service/job_manager.h"

namespace drcmpc::service {

class TrainingBackend {
 public:
  virtual ~TrainingBackend() = default;
  // Checks a training configuration before a job is queued (FieldError naming the field), so a
  // bad one is a 400 and not a failed job.
  virtual void checkConfig(const nlohmann::json& config) const = 0;
  virtual void checkRecords(const std::vector<nlohmann::json>& records) const = 0;
  // Fits a new version of `name` and publishes it as the active one; returns its version.
  virtual int trainAndPublish(ModelStore& store, const std::string& name,
                              const nlohmann::json& config, const JobProgress& progress) = 0;
  virtual int updateModelWithEpisodes(ModelStore& store, const std::string& name,
                                      const std::vector<nlohmann::json>& records,
                                      const JobProgress& progress) = 0;
};

// The fixture refit. Configuration (every field optional):
//   {"samples": N_s (8), "episodes": E (40), "seed": S (7),
//    "hold_ms": H (0: stands in for a long training run, reporting progress every 50 ms and
//               cancellable, before publishing; for tests of the job system)}
// Episode-log records are refused (FieldError "records") until the trainer lands.
std::unique_ptr<TrainingBackend> makeFixtureTrainingBackend();

}  // namespace drcmpc::service
