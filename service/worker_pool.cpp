#include "service/worker_pool.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <stdexcept>

#include "core/planner/planner.h"
#include "core/predict/context.h"
#include "service/dds_convert.h"
#include "service/worker_process.h"
#include "service/worker_protocol.h"

namespace drcmpc::service {

const char* toString(Source s) { return s == Source::Http ? "http" : "dds"; }

PlanResponse brakingResponse(const PlannerConfig& config, const PlanJob& job,
                             const std::string& why) {
  PlanResponse r;
  r.request_id = job.request.request_id;
  r.planner = job.request.planner;
  r.status = PlanStatus::Fallback;
  r.message = why + "; braking plan";
  r.solver_status = "not_solved";
  if (job.model && job.request.planner != "nmpc") {
    r.model_name = job.model->name;
    r.model_version = job.model->version;
  }
  brakingPlan(config, job.request.ego, r.controls, r.states);
  for (const ObstacleObservation& o : job.request.obstacles) {
    ObstaclePrediction p;
    p.id = o.id;
    p.predictor = "constant_velocity";
    for (int i = 1; i <= config.horizon; ++i)
      p.predicted.push_back(constantVelocityPosition(o.state, i, config.model.dt));
    r.obstacles.push_back(std::move(p));
  }
  return r;
}

WorkerPool::WorkerPool(int workers, std::size_t capacity, PlannerConfig config,
                       WorkerCommand command, std::shared_ptr<const ServedModel> warm)
    : capacity_(capacity), workers_(std::max(1, workers)), config_(std::move(config)) {
  std::vector<std::string> argv = {
      command.executable, "--planner-config", command.planner_config,    "--store",
      command.store_root, "--parent-pid",     std::to_string(::getpid())};
  if (warm) {
    argv.push_back("--warm-model");
    argv.push_back(warm->key());
  }
  pids_.assign(static_cast<std::size_t>(workers_), 0);
  // Start every process here, so that a worker that cannot start fails the service's start.
  std::vector<std::unique_ptr<WorkerProcess>> processes;
  for (int w = 0; w < workers_; ++w) {
    processes.push_back(std::make_unique<WorkerProcess>(argv));
    processes.back()->start();
    pids_[static_cast<std::size_t>(w)] = processes.back()->pid();
  }
  for (int w = 0; w < workers_; ++w)
    threads_.emplace_back([this, w, p = processes[static_cast<std::size_t>(w)].release()] {
      drive(w, std::unique_ptr<WorkerProcess>(p));
    });
}

void WorkerPool::drive(int slot, std::unique_ptr<WorkerProcess> process) {
  for (;;) {
    PlanJob job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      ready_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) break;  // stopping, and every queued job is done
      job = std::move(queue_.front());
      queue_.pop_front();
    }
    const std::string key = job.model ? job.model->key() : std::string();
    const std::string frame = encode(dds::toMsg(job.request, job.client_id, key));
    std::optional<std::string> reply = process->exchange(frame);
    PlanResponse response;
    std::optional<PlanResponse> decoded;
    if (reply) {
      try {
        decoded = dds::responseFromMsg(decodeResponse(*reply));
      } catch (const std::exception&) {
      }
    }
    if (decoded) {
      response = std::move(*decoded);
    } else {
      const std::string why = "the planner process failed (" +
                              (reply ? std::string("bad reply") : process->lastExit()) + ")";
      std::fprintf(stderr, "drcmpc-service: worker %d: %s; restarting it\n", slot, why.c_str());
      response = brakingResponse(config_, job, why);
      process->stop(0);
      try {
        process->start();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "drcmpc-service: worker %d cannot restart: %s\n", slot, e.what());
      }
      std::lock_guard<std::mutex> lock(mutex_);
      ++restarts_;
      pids_[static_cast<std::size_t>(slot)] = process->pid();
    }
    try {
      job.done(job, response);
    } catch (...) {
      // A failing completion (a closed connection) must not take the driver down.
    }
  }
  process->stop();
}

WorkerPool::~WorkerPool() { shutdown(); }

bool WorkerPool::trySubmit(PlanJob& job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_ || queue_.size() >= capacity_) return false;
    queue_.push_back(std::move(job));
  }
  ready_.notify_one();
  return true;
}

void WorkerPool::shutdown() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  ready_.notify_all();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
}

std::size_t WorkerPool::depth() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size();
}

std::uint64_t WorkerPool::restarts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return restarts_;
}

std::vector<int> WorkerPool::workerPids() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pids_;
}

}  // namespace drcmpc::service
