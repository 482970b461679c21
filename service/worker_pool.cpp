#include "service/worker_pool.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <stdexcept>

#include "core/planner/planner.h"
#include "service/worker_process.h"
#include "service/worker_protocol.h"
#include "wire/dds_convert.h"

namespace drcmpc::service {

const char* toString(Source s) { return s == Source::Http ? "http" : "dds"; }

PlanResponse brakingResponse(const PlannerConfig& config, const PlanJob& job,
                             const std::string& why) {
  PlanResponse r;
  r.request_id = job.request.request_id;
  r.planner = job.request.planner;
  r.message = why + "; ";
  r.solver_status = "not_solved";
  if (job.model && job.request.planner != "nmpc") {
    r.model_name = job.model->name;
    r.model_version = job.model->version;
  }
  brake(config, job.request, FallbackCause::WorkerLost, r);
  return r;
}

WorkerPool::WorkerPool(int workers, std::size_t capacity, PlannerConfig config,
                       WorkerCommand command, std::shared_ptr<const ServedModel> warm)
    : capacity_(capacity), config_(std::move(config)) {
  std::vector<std::string> argv = {
      command.executable, "--planner-config", command.planner_config,    "--store",
      command.store_root, "--parent-pid",     std::to_string(::getpid())};
  if (warm) {
    argv.push_back("--warm-model");
    argv.push_back(warm->key());
  }
  // Every process starts here, so that a worker that cannot start fails the service's start.
  slots_.resize(static_cast<std::size_t>(std::max(1, workers)));
  for (Slot& s : slots_) {
    s.process = std::make_unique<WorkerProcess>(argv);
    s.process->start();
  }
  for (std::size_t k = 0; k < slots_.size(); ++k) threads_.emplace_back([this] { runQueued(); });
}

WorkerPool::~WorkerPool() { shutdown(); }

std::size_t WorkerPool::acquire(std::unique_lock<std::mutex>& lock) {
  auto free = [&]() -> std::size_t {
    for (std::size_t k = 0; k < slots_.size(); ++k)
      if (!slots_[k].busy) return k;
    return slots_.size();
  };
  std::size_t slot = free();
  while (slot == slots_.size()) {
    slot_free_.wait(lock);
    slot = free();
  }
  slots_[slot].busy = true;
  return slot;
}

void WorkerPool::release(std::size_t slot) {
  bool stopping = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    slots_[slot].busy = false;
    stopping = stopping_;
  }
  // While stopping, shutdown() waits on the same condition: wake everyone so it is not the one
  // waiter that a single notification picks while a solver-bound caller sleeps on.
  if (stopping)
    slot_free_.notify_all();
  else
    slot_free_.notify_one();
}

void WorkerPool::solve(std::size_t slot, PlanJob& job) {
  WorkerProcess& process = *slots_[slot].process;
  const std::string key = job.model ? job.model->key() : std::string();
  std::optional<std::string> reply =
      process.exchange(encode(dds::toMsg(job.request, job.client_id, key)));
  std::optional<PlanResponse> decoded;
  if (reply) {
    try {
      decoded = dds::responseFromMsg(decodeResponse(*reply));
    } catch (const std::exception&) {
    }
  }
  PlanResponse response;
  if (decoded) {
    response = std::move(*decoded);
  } else {
    const std::string why = "the planner process failed (" +
                            (reply ? std::string("bad reply") : process.lastExit()) + ")";
    std::fprintf(stderr, "drcmpc-service: worker %zu: %s; restarting it\n", slot, why.c_str());
    response = brakingResponse(config_, job, why);
    process.stop(0);
    try {
      process.start();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "drcmpc-service: worker %zu cannot restart: %s\n", slot, e.what());
    }
    std::lock_guard<std::mutex> lock(mutex_);
    ++restarts_;
  }
  // The worker is free before the answer goes out (DDS answers from done; HTTP after it).
  release(slot);
  try {
    job.done(job, response);
  } catch (...) {
    // A failing completion (a closed connection) must not take the pool down.
  }
}

bool WorkerPool::run(PlanJob& job) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (stopping_) return false;
  const bool must_wait = std::all_of(slots_.begin(), slots_.end(), [](auto& s) { return s.busy; });
  if (must_wait && waiting_ >= capacity_) return false;
  ++waiting_;
  const std::size_t slot = acquire(lock);
  --waiting_;
  lock.unlock();
  solve(slot, job);  // releases the slot
  return true;
}

bool WorkerPool::trySubmit(PlanJob& job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return false;
    const bool must_wait =
        std::all_of(slots_.begin(), slots_.end(), [](auto& s) { return s.busy; });
    if (must_wait && waiting_ >= capacity_) return false;
    ++waiting_;
    queue_.push_back(std::move(job));
  }
  queued_.notify_one();
  return true;
}

void WorkerPool::runQueued() {
  for (;;) {
    std::unique_lock<std::mutex> lock(mutex_);
    queued_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, and every queued job is done
    PlanJob job = std::move(queue_.front());
    queue_.pop_front();
    const std::size_t slot = acquire(lock);  // still counted in waiting_ until it has a worker
    --waiting_;
    lock.unlock();
    solve(slot, job);  // releases the slot
  }
}

void WorkerPool::shutdown() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
  }
  queued_.notify_all();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
  // Callers of run() admitted before the stop finish first (the HTTP server has joined its
  // threads before the service calls this, so normally none is left).
  std::unique_lock<std::mutex> lock(mutex_);
  slot_free_.wait(lock, [&] {
    return waiting_ == 0 &&
           std::none_of(slots_.begin(), slots_.end(), [](auto& s) { return s.busy; });
  });
  for (Slot& s : slots_) s.process->stop();
}

std::size_t WorkerPool::depth() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return waiting_;
}

std::uint64_t WorkerPool::restarts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return restarts_;
}

}  // namespace drcmpc::service
