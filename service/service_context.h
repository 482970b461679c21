#pragma once
// What the edges (HTTP, DDS) of a running service reach: the parts, owned by Service.
#include <chrono>

#include "core/planner/planner_config.h"
#include "io/model_store.h"
#include "service/job_manager.h"
#include "service/metrics.h"
#include "service/model_registry.h"
#include "service/plan_gateway.h"
#include "service/response_log.h"
#include "service/service_config.h"
#include "service/training_backend.h"
#include "service/worker_pool.h"

namespace drcmpc::service {

struct ServiceContext {
  const ServiceConfig& config;
  const PlannerConfig& planner_config;
  ModelStore& store;
  ModelRegistry& models;
  WorkerPool& pool;
  ResponseLog& log;
  Metrics& metrics;
  PlanGateway& gateway;
  JobManager& jobs;
  TrainingBackend& training;
  std::chrono::steady_clock::time_point started;
};

}  // namespace drcmpc::service
