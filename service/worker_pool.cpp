#include "service/worker_pool.h"

#include <algorithm>
#include <cstdint>

#include "core/planner/planner.h"

namespace drcmpc::service {
namespace {

// Suites a worker keeps: the active version, plus a few versions named explicitly. Each holds
// three NLPs and a model, so the number is small.
constexpr std::size_t kSuitesPerWorker = 3;

struct CachedSuite {
  std::string key;
  std::shared_ptr<const ServedModel> model;  // keeps the FittedCkme the suite points into alive
  std::unique_ptr<PlannerSuite> suite;
  std::uint64_t last_used = 0;
};

}  // namespace

const char* toString(Source s) { return s == Source::Http ? "http" : "dds"; }

WorkerPool::WorkerPool(int workers, std::size_t capacity, PlannerConfig config,
                       std::shared_ptr<const ServedModel> warm)
    : capacity_(capacity), config_(std::move(config)) {
  for (int w = 0; w < std::max(1, workers); ++w) threads_.emplace_back([this, warm] { run(warm); });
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

void WorkerPool::run(std::shared_ptr<const ServedModel> warm) {
  std::vector<CachedSuite> suites;
  std::uint64_t clock = 0;
  auto suiteFor = [&](const std::shared_ptr<const ServedModel>& model) -> PlannerSuite& {
    const std::string key = model ? model->key() : std::string();
    for (auto& s : suites)
      if (s.key == key) {
        s.last_used = ++clock;
        return *s.suite;
      }
    if (suites.size() >= kSuitesPerWorker)
      suites.erase(std::min_element(suites.begin(), suites.end(),
                                    [](auto& a, auto& b) { return a.last_used < b.last_used; }));
    suites.push_back({key, model,
                      std::make_unique<PlannerSuite>(config_, model ? model->fitted : nullptr),
                      ++clock});
    return *suites.back().suite;
  };
  suiteFor(warm);
  for (;;) {
    PlanJob job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      ready_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, and every queued job is done
      job = std::move(queue_.front());
      queue_.pop_front();
    }
    PlanResponse response = suiteFor(job.model).plan(job.request);  // never throws
    try {
      job.done(job, response);
    } catch (...) {
      // A failing completion (a closed connection, a full disk) must not take the worker down;
      // the completion itself reports what it can.
    }
  }
}

}  // namespace drcmpc::service
