#include "service/job_manager.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/json_read.h"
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

namespace {

using nlohmann::json;

json recordOf(const JobInfo& j) {
  return {{"id", j.id},
          {"kind", j.kind},
          {"model", j.model},
          {"state", toString(j.state)},
          {"progress", j.progress},
          {"stage", j.stage},
          {"error", j.error},
          {"version", j.version ? json(*j.version) : json(nullptr)},
          {"created", j.created},
          {"started", j.started},
          {"finished", j.finished}};
}

JobInfo jobOf(const json& r) {
  JobInfo j;
  j.id = r.at("id").get<std::string>();
  j.kind = r.at("kind").get<std::string>();
  j.model = r.at("model").get<std::string>();
  const std::string state = r.at("state").get<std::string>();
  j.state = state == "succeeded" ? JobState::Succeeded
            : state == "failed"  ? JobState::Failed
            : state == "running" ? JobState::Running
                                 : JobState::Queued;
  j.progress = r.at("progress").get<double>();
  j.stage = r.at("stage").get<std::string>();
  j.error = r.at("error").get<std::string>();
  if (!r.at("version").is_null()) j.version = r.at("version").get<int>();
  j.created = r.at("created").get<std::string>();
  j.started = r.at("started").get<std::string>();
  j.finished = r.at("finished").get<std::string>();
  return j;
}

}  // namespace

JobManager::JobManager(std::size_t max_kept, std::function<void(const JobInfo&)> on_success,
                       std::string records_file)
    : max_kept_(max_kept),
      records_file_(std::move(records_file)),
      on_success_(std::move(on_success)) {
  load();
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
  const std::size_t waiting =
      static_cast<std::size_t>(std::count_if(jobs_.begin(), jobs_.end(), [](const auto& entry) {
        return entry.second.state == JobState::Queued || entry.second.state == JobState::Running;
      }));
  if (waiting >= max_waiting_)
    throw JobQueueFull("jobs: " + std::to_string(waiting) +
                       " training jobs are queued or running already, the limit "
                       "(max_jobs_waiting); retry once one has finished");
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
  save();
  wake_.notify_one();
  return info;
}

void JobManager::setMaxWaiting(std::size_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  max_waiting_ = n;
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
        save();
        return;
      }
      id = queue_.front().first;
      work = std::move(queue_.front().second);
      queue_.pop_front();
      JobInfo& j = jobs_[id];
      j.state = JobState::Running;
      j.stage = "starting";
      j.started = isoTimeNow();
      save();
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
    save();
  }
}

void JobManager::load() {
  if (records_file_.empty() || !std::filesystem::exists(records_file_)) return;
  try {
    const json records = json_read::parseFile(records_file_);
    for (const json& r : records.at("jobs")) {
      JobInfo j = jobOf(r);
      if (j.state == JobState::Queued || j.state == JobState::Running) {
        j.state = JobState::Failed;
        j.error = "the service stopped before the job finished";
        j.finished = isoTimeNow();
      }
      if (jobs_.count(j.id)) continue;
      order_.push_back(j.id);
      jobs_[j.id] = std::move(j);
    }
  } catch (const std::exception& e) {
    // The jobs are a convenience; a damaged file must not stop the service.
    std::fprintf(stderr, "drcmpc-service: ignoring the job records in %s: %s\n",
                 records_file_.c_str(), e.what());
  }
  forget();
}

void JobManager::save() {
  if (records_file_.empty()) return;
  json list = json::array();
  for (const std::string& id : order_) list.push_back(recordOf(jobs_.at(id)));
  try {
    writeFileAtomically(records_file_, json{{"jobs", list}}.dump(1) + "\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drcmpc-service: cannot write the job records: %s\n", e.what());
  }
}

}  // namespace drcmpc::service
