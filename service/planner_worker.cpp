#include "service/planner_worker.h"

#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <vector>

#include "core/planner/planner.h"
#include "io/model_store.h"
#include "io/planner_config_json.h"
#include "service/worker_protocol.h"
#include "wire/dds_convert.h"
#include "wire/model_ref.h"

namespace drcmpc::service {
namespace {

// Suites kept: the active version and a few named explicitly (each holds three NLPs).
constexpr std::size_t kSuites = 3;

struct Suite {
  std::string key;
  std::unique_ptr<PlannerSuite> suite;
  std::uint64_t last_used = 0;
};

class Planners {
 public:
  Planners(PlannerConfig config, std::string store_root)
      : config_(std::move(config)), store_(std::move(store_root)) {}

  PlannerSuite& forKey(const std::string& key) {
    for (auto& s : suites_)
      if (s.key == key) {
        s.last_used = ++clock_;
        return *s.suite;
      }
    std::shared_ptr<const FittedCkme> model;
    if (!key.empty()) {
      const wire::ModelRef ref = wire::parseModelRef(key);
      CkmeModel m = store_.load(ref.name, ref.version);
      m.name = ref.name;
      m.version = *ref.version;
      model = std::make_shared<const FittedCkme>(std::move(m), config_.features);
    }
    if (suites_.size() >= kSuites) {
      auto oldest = suites_.begin();
      for (auto it = suites_.begin(); it != suites_.end(); ++it)
        if (it->last_used < oldest->last_used) oldest = it;
      suites_.erase(oldest);
    }
    suites_.push_back({key, std::make_unique<PlannerSuite>(config_, model), ++clock_});
    return *suites_.back().suite;
  }

 private:
  PlannerConfig config_;
  ModelStore store_;
  std::vector<Suite> suites_;
  std::uint64_t clock_ = 0;
};

}  // namespace

int runPlannerWorker(const PlannerWorkerSetup& setup) {
  // Stop signals are the service's business; if the service dies, so does this worker.
  ::signal(SIGINT, SIG_IGN);
  ::signal(SIGTERM, SIG_IGN);
  ::signal(SIGPIPE, SIG_IGN);
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  // The service may have died before the line above took effect.
  if (setup.parent_pid > 0 && ::getppid() != setup.parent_pid) return 0;
  const PlannerConfig config =
      setup.planner_config.empty() ? PlannerConfig{} : loadPlannerConfigFile(setup.planner_config);
  Planners planners(config, setup.store_root);
  try {
    planners.forKey(setup.warm_model);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drcmpc-service worker: cannot build planners for '%s': %s\n",
                 setup.warm_model.c_str(), e.what());
  }
  std::string frame;
  while (readFrame(setup.fd, frame)) {
    msg::PlanResponseMsg out;
    try {
      const WireRequest wire = dds::fromMsg(decodeRequest(frame));
      PlanResponse response;
      try {
        response = planners.forKey(wire.model).plan(wire.request);
      } catch (const std::exception& e) {
        // A model the service resolved but this worker cannot load (the store changed under
        // it): refuse naming the model rather than plan with another one.
        response.request_id = wire.request.request_id;
        response.planner = wire.request.planner;
        response.status = PlanStatus::Invalid;
        response.field = "model";
        response.message = std::string("model: ") + e.what();
      }
      out = dds::toMsg(response, wire.client_id);
    } catch (const std::exception& e) {
      out = dds::statusMsg("", "", "invalid", e.what(), "request");
    }
    if (!writeFrame(setup.fd, encode(out))) break;
  }
  return 0;
}

}  // namespace drcmpc::service
