#include "service/training_worker.h"

#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "io/json_field_error.h"
#include "io/model_store.h"
#include "service/worker_protocol.h"
#include "trainer/model_update.h"

namespace drcmpc::service {

int runTrainingWorker(int fd, const std::string& store_root, int parent_pid) {
  ::signal(SIGINT, SIG_IGN);  // the service cancels jobs itself (SIGKILL to this group)
  ::signal(SIGTERM, SIG_IGN);
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (parent_pid > 0 && ::getppid() != parent_pid) return 2;  // the service died before prctl
  using nlohmann::json;
  std::string frame;
  if (!readFrame(fd, frame)) return 2;
  json result;
  try {
    const json job = json::parse(frame);
    ModelStore store(store_root);
    const TrainingProgress progress = [fd](double fraction, const std::string& stage) {
      writeFrame(fd, json{{"progress", fraction}, {"stage", stage}}.dump());
    };
    const std::string name = job.at("name");
    PublishedModel published;
    if (job.at("kind") == "train") {
      published = trainAndPublish(store, name, job.at("config"), progress,
                                  job.value("base_dir", std::string(".")));
    } else {
      const std::vector<json> records(job.at("records").begin(), job.at("records").end());
      published = updateModelWithEpisodes(store, name, records, progress);
    }
    result = {{"version", published.version}};
  } catch (const FieldError& e) {
    result = {{"error", e.what()}, {"field", e.field()}};
  } catch (const StoreError& e) {
    result = {{"error", e.what()}, {"field", e.field()}};
  } catch (const std::exception& e) {
    result = {{"error", e.what()}, {"field", nullptr}};
  }
  return writeFrame(fd, result.dump()) ? 0 : 2;
}

}  // namespace drcmpc::service
