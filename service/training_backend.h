#pragma once
// What a training job does, behind one seam so the job system and the HTTP API do not depend on
// how training runs. The backend runs the trainer (trainer/model_update.h) in a training process
// per job (service/training_worker.h), relaying its progress; a cancelled job kills that process.
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "service/job_manager.h"

namespace drcmpc::service {

class TrainingBackend {
 public:
  virtual ~TrainingBackend() = default;
  // Check a training configuration or episode-log records before a job is queued (FieldError
  // naming the field), so bad input is a 400 and not a failed job.
  virtual void checkConfig(const nlohmann::json& config) const = 0;
  virtual void checkRecords(const std::vector<nlohmann::json>& records) const = 0;
  // Fit a new version of `name` and publish it as the active one; return its version.
  virtual int trainAndPublish(const std::string& name, const nlohmann::json& config,
                              const JobProgress& progress) = 0;
  virtual int updateModelWithEpisodes(const std::string& name,
                                      const std::vector<nlohmann::json>& records,
                                      const JobProgress& progress) = 0;
};

// executable: drcmpc-service itself. base_dir: where scenario paths in configurations are
// resolved (the service's config/train, so config/train/*.json can be posted as they are).
std::unique_ptr<TrainingBackend> makeProcessTrainingBackend(std::string executable,
                                                            std::string store_root,
                                                            std::string base_dir,
                                                            std::string files_dir);

}  // namespace drcmpc::service
