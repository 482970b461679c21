#include "service/service.h"

#include <cstdio>

#include "io/model_json.h"
#include "io/model_store.h"
#include "io/planner_config_json.h"
#include "service/dds_bridge.h"
#include "service/http_api.h"
#include "service/iso_time.h"
#include "service/service_context.h"
#include "service/worker_process.h"
#include "trainer/fixture_model.h"

namespace drcmpc::service {

struct Service::Parts {
  ServiceConfig config;
  PlannerConfig planner_config;
  ModelStore store;
  ModelRegistry models;
  ResponseLog log;
  Metrics metrics;
  std::unique_ptr<WorkerPool> pool;
  std::unique_ptr<PlanGateway> gateway;
  std::unique_ptr<TrainingBackend> training;
  std::unique_ptr<JobManager> jobs;
  std::unique_ptr<DdsBridge> dds;
  std::unique_ptr<ServiceContext> context;
  std::unique_ptr<HttpApi> http;
  int port = 0;

  static PlannerConfig plannerConfig(const ServiceConfig& c) {
    return c.planner_config.empty() ? PlannerConfig{} : loadPlannerConfigFile(c.planner_config);
  }

  // The default model, made when missing (the README's run command starts from an empty store).
  void ensureDefaultModel() {
    const ModelsConfig& m = config.models;
    try {
      ModelStore::validateName(m.default_name);
    } catch (const StoreError& e) {
      throw FieldError("models.default", e.what());
    }
    if (store.has(m.default_name)) return;
    if (!m.create_default)
      throw FieldError("models.default", "the store has no model '" + m.default_name +
                                             "' and models.create_default is false");
    const CkmeModel seed = m.seed_file.empty() ? makeFixtureModel({}) : loadModelFile(m.seed_file);
    const int v = store.publish(m.default_name, seed, "", true);
    std::fprintf(
        stderr, "drcmpc-service: created model '%s' version %d from %s\n", m.default_name.c_str(),
        v, m.seed_file.empty() ? "the fixture (trainer/fixture_model.h)" : m.seed_file.c_str());
  }

  explicit Parts(ServiceConfig c)
      : config(std::move(c)),
        planner_config(plannerConfig(config)),
        store(config.models.store),
        models(store, planner_config.features),
        log(config.log.dir, config.log.rotate_bytes) {
    ensureDefaultModel();
    models.loadAll();
    pool = std::make_unique<WorkerPool>(
        config.effectiveWorkers(), static_cast<std::size_t>(config.queue_capacity), planner_config,
        WorkerCommand{selfExecutable(), config.planner_config, config.models.store},
        models.active(config.models.default_name));
    gateway = std::make_unique<PlanGateway>(planner_config, models, *pool, log, metrics,
                                            config.models.default_name, config.request_bounds);
    training = makeProcessTrainingBackend(selfExecutable(), config.models.store,
                                          config.training_base_dir, config.training_files_dir);
    // A finished job's version is served before the job reads as succeeded.
    // The job records live beside the models they published (a file: not a model folder).
    jobs = std::make_unique<JobManager>(
        static_cast<std::size_t>(config.max_jobs_kept),
        [this](const JobInfo& job) { models.refresh(job.model); },
        config.models.store + "/jobs.json");
    jobs->setMaxWaiting(static_cast<std::size_t>(config.max_jobs_waiting));
    if (config.dds.enabled) dds = std::make_unique<DdsBridge>(config.dds, *gateway);
    models.setEventSink([this](const ModelEvent& e) {
      metrics.modelEvent();
      if (dds) dds->publishModelEvent(e);
      std::fprintf(stderr, "drcmpc-service: model '%s' version %d active (was %d)\n",
                   e.name.c_str(), e.version, e.previous_version);
    });
    // model_events is transient local: a subscriber that joins later gets the models active at
    // start-up too, not only the activations since (docs/ros2.md).
    if (dds)
      for (const auto& [name, version] : models.activeVersions())
        dds->publishModelEvent({"activated", name, version, 0, isoTimeNow()});
    context.reset(new ServiceContext{config, planner_config, store, models, *pool, log, metrics,
                                     *gateway, *jobs, *training, std::chrono::steady_clock::now()});
    http = std::make_unique<HttpApi>(*context);
    port = http->bind();
  }

  // Members are destroyed in reverse order; make the order of a shutdown explicit instead.
  ~Parts() {
    if (http) http->stop();
    if (jobs) jobs->shutdown();
    if (pool) pool->shutdown();
    dds.reset();
  }
};

Service::Service(ServiceConfig config) : parts_(std::make_unique<Parts>(std::move(config))) {}

Service::~Service() = default;

int Service::httpPort() const { return parts_->port; }

void Service::requestStop() {
  stop_requested_ = true;
  if (parts_->dds) parts_->dds->stopAccepting();
  parts_->http->stop();
}

void Service::run() {
  if (!stop_requested_) parts_->http->run();  // returns once stopped, in-flight requests done
  if (parts_->dds) parts_->dds->stopAccepting();
  parts_->jobs->shutdown();
  parts_->pool->shutdown();  // every admitted request answered (DDS answers written here)
  parts_->dds.reset();
  parts_->log.flush();
}

}  // namespace drcmpc::service
