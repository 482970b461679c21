#pragma once
// The planner threads. Each worker owns its planners (a PlannerSuite per model version it has
// served, the NLPs built once and reused request after request); a suite is rebuilt only when a
// request names a model version the worker has not served recently. Requests wait in a bounded
// queue: when it is full, trySubmit refuses at once (the caller answers 503 / "busy") instead of
// letting waiting time grow without bound.
//
// Warm starts: a worker's planner starts from its previous plan only when the new ego state is
// within warm_start_radius of that plan's x(1) (core/planner), so requests of unrelated clients
// sharing a worker do not start each other badly; they just start cold.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/planner/plan_types.h"
#include "core/planner/planner_config.h"
#include "service/model_registry.h"

namespace drcmpc::service {

enum class Source { Http, Dds };
const char* toString(Source s);

struct PlanJob {
  PlanRequest request;
  std::shared_ptr<const ServedModel> model;  // nullptr: no model (NMPC only)
  Source source = Source::Http;
  std::string client_id;
  // Called on the worker thread with the response, exactly once.
  std::function<void(const PlanJob&, PlanResponse&)> done;
};

class WorkerPool {
 public:
  // warm: the model whose planners every worker builds before taking requests (may be null).
  WorkerPool(int workers, std::size_t capacity, PlannerConfig config,
             std::shared_ptr<const ServedModel> warm);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // false (and the job untouched) when the queue is full or the pool is shutting down.
  bool trySubmit(PlanJob& job);
  // Refuses new jobs, lets the workers finish every job already queued, joins them.
  void shutdown();

  std::size_t depth() const;  // jobs waiting (not those being solved)
  std::size_t capacity() const { return capacity_; }
  int workers() const { return static_cast<int>(threads_.size()); }

 private:
  void run(std::shared_ptr<const ServedModel> warm);

  const std::size_t capacity_;
  const PlannerConfig config_;
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<PlanJob> queue_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace drcmpc::service
