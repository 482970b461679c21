#pragma once
// The planner workers: N planner processes (service/planner_worker.h explains why processes).
// A request is solved on the caller's own thread, which hands it to a free worker process and
// waits for the answer (run(): the HTTP threads), or on one of the pool's threads for callers
// that must not block (trySubmit(): the DDS listener). Either way at most `capacity` requests
// wait for a worker: beyond that they are refused at once (the caller answers 503 / "busy")
// instead of letting waiting time grow without bound.
//
// Each worker owns its planners (a PlannerSuite per model version it serves, the NLPs built once
// and reused); they are rebuilt only when a request names a version the worker has not served
// recently. Warm starts: a planner starts from its previous plan only when the new ego state is
// within warm_start_radius of that plan's x(1) (core/planner), so requests of unrelated clients
// sharing a worker just start cold.
//
// A worker that dies (a solver abort) is restarted; the request it was solving gets the braking
// plan of the fallback path, status "fallback", with a message saying so.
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

class WorkerProcess;

enum class Source { Http, Dds };
const char* toString(Source s);

struct PlanJob {
  PlanRequest request;
  std::shared_ptr<const ServedModel> model;  // nullptr: no model (NMPC only)
  Source source = Source::Http;
  std::string client_id;
  // Called on a driver thread with the response, exactly once.
  std::function<void(const PlanJob&, PlanResponse&)> done;
};

// How to start a planner process.
struct WorkerCommand {
  std::string executable;      // drcmpc-service itself (selfExecutable())
  std::string planner_config;  // path, or "" for the built-in defaults
  std::string store_root;
};

class WorkerPool {
 public:
  // warm: the model whose planners every worker builds before taking requests (may be null).
  // Throws when a worker cannot be started.
  WorkerPool(int workers, std::size_t capacity, PlannerConfig config, WorkerCommand command,
             std::shared_ptr<const ServedModel> warm);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Solves the job on this thread (job.done is called here before it returns). false, and the
  // job untouched, when the pool is stopping or capacity requests are waiting already.
  bool run(PlanJob& job);
  // The same on one of the pool's threads, for callers that must not block.
  bool trySubmit(PlanJob& job);
  // Refuses new jobs, finishes every job already admitted, stops the processes.
  void shutdown();

  std::size_t depth() const;  // requests waiting for a worker (not those being solved)
  std::size_t capacity() const { return capacity_; }
  int workers() const { return static_cast<int>(slots_.size()); }
  std::uint64_t restarts() const;

 private:
  struct Slot {
    std::unique_ptr<WorkerProcess> process;
    bool busy = false;
  };
  // With the lock held: waits for a free worker and marks it busy.
  std::size_t acquire(std::unique_lock<std::mutex>& lock);
  void release(std::size_t slot);
  // Without the lock: the exchange with the slot's process, a restart if it died, the slot's
  // release, job.done. Released before done, so that a client that sends its next request as
  // soon as it has the answer finds this worker free: a sequential client stays on one worker
  // (the lowest free one), whose warm start then follows its previous plan.
  void solve(std::size_t slot, PlanJob& job);
  void runQueued();

  const std::size_t capacity_;
  const PlannerConfig config_;
  mutable std::mutex mutex_;
  std::condition_variable slot_free_;
  std::condition_variable queued_;
  std::vector<Slot> slots_;
  std::size_t waiting_ = 0;  // callers blocked in run() plus jobs queued or waiting in threads_
  std::deque<PlanJob> queue_;
  bool stopping_ = false;
  std::uint64_t restarts_ = 0;
  std::vector<std::thread> threads_;
};

// The fallback answer when no planner could answer: the braking plan with constant-velocity
// predictions (core/planner's fallback contract).
PlanResponse brakingResponse(const PlannerConfig& config, const PlanJob& job,
                             const std::string& why);

}  // namespace drcmpc::service
