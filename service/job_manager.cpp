#include "service/job_manager.h"

#include <chrono>
#include <cstdio>

#include "service/iso_time.h"

namespace drcmpc::service {

const char* toString(JobState s) {
  switch (s) {
    case JobState::Queued:
      return "queued";
    case JobState::Running:
      return "running";
    case JobState::Succeeded:
      return "succeeded";
    case JobState::Failed:
      return "failed";
  }
  return "?";
}

JobManager::JobManager(std::size_t max_kept, std::function<void(const JobInfo&)> on_success)
    : max_kept_(max_kept), on_success_(std::move(on_success)) {
  char buf[32];
  const auto secs = std::chrono::duration_cast<std::chrono::seconds>(
                        std::chrono::system_clock::now().time_since_epoch())
                        .count();
  std::snprintf(buf, sizeof buf, "%llx", static_cast<unsigned long long>(secs));
  prefix_ = buf;
  thread_ = std::thread([this] { run(); });
}

JobManager::~JobManager() { shutdown(); }

JobInfo JobManager::submit(const std::string& kind, const std::string& model, JobWork work) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (stopping_) throw std::runtime_error("the service is shutting down");
  JobInfo info;
  info.id = "job-" + prefix_ + "-" + std::to_string(next_++);
  info.kind = kind;
  info.model = model;
  info.created = isoTimeNow();
  info.stage = "queued";
  jobs_[info.id] = info;
  order_.push_back(info.id);
  queue_.emplace_back(info.id, std::move(work));
  forget();
  wake_.notify_one();
  return info;
}

std::optional<JobInfo> JobManager::get(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  return it->second;
}

std::map<std::string, int> JobManager::countByState() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::map<std::string, int> out;
  for (const auto& [id, j] : jobs_) ++out[toString(j.state)];
  return out;
}

void JobManager::forget() {
  for (auto it = order_.begin(); jobs_.size() > max_kept_ && it != order_.end();) {
    const JobInfo& j = jobs_[*it];
    if (j.state == JobState::Succeeded || j.state == JobState::Failed) {
      jobs_.erase(*it);
      it = order_.erase(it);
    } else {
      ++it;
    }
  }
}

void JobManager::shutdown() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_ && !thread_.joinable()) return;
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void JobManager::run() {
  for (;;) {
    std::string id;
    JobWork work;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) {
        for (auto& [qid, w] : queue_) {
          JobInfo& j = jobs_[qid];
          j.state = JobState::Failed;
          j.error = JobCancelled().what();
          j.finished = isoTimeNow();
        }
        queue_.clear();
        return;
      }
      id = queue_.front().first;
      work = std::move(queue_.front().second);
      queue_.pop_front();
      JobInfo& j = jobs_[id];
      j.state = JobState::Running;
      j.stage = "starting";
      j.started = isoTimeNow();
    }
    const JobProgress progress = [this, &id](double fraction, const std::string& stage) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_) throw JobCancelled();
      JobInfo& j = jobs_[id];
      j.progress = std::min(1.0, std::max(j.progress, fraction));
      j.stage = stage;
    };
    std::optional<int> version;
    std::string error;
    try {
      version = work(progress);
      // Serve the new version before the job reads as succeeded: a client that sees
      // "succeeded" and plans next must get the new model.
      if (on_success_) {
        JobInfo published = *get(id);
        published.version = version;
        on_success_(published);
      }
    } catch (const std::exception& e) {
      error = version ? std::string("published version ") + std::to_string(*version) +
                            ", but serving it failed: " + e.what()
                      : e.what();
      version.reset();
    } catch (...) {
      error = "unknown error";
      version.reset();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    JobInfo& j = jobs_[id];
    if (version) {
      j.state = JobState::Succeeded;
      j.version = version;
      j.progress = 1.0;
      j.stage = "published";
    } else {
      j.state = JobState::Failed;
      j.error = error;
    }
    j.finished = isoTimeNow();
    forget();
  }
}

}  // namespace drcmpc::service
