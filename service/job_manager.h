#pragma once
// Training jobs: POST /v1/train queues one and answers 202 with its id; one background thread
// runs them in order (training is CPU-bound: running two at once on the planners' cores would
// only slow everything down). A job is a std::function that reports progress and returns the
// version it published, so the job system does not depend on what training does.
//
// States: queued -> running -> succeeded | failed. With a records file, the jobs are also kept
// there (rewritten atomically at every change of state), so that after a restart a job still
// reads as what it became: one the restart interrupted reads as failed, not as unknown. At
// shutdown a running job is
// cancelled at its next progress report (the report throws JobCancelled), which leaves the
// store as it was: publishing is the job's last, atomic step.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

namespace drcmpc::service {

enum class JobState { Queued, Running, Succeeded, Failed };
const char* toString(JobState s);

struct JobInfo {
  std::string id;
  std::string kind;   // "train" | "update"
  std::string model;  // the model name it publishes
  JobState state = JobState::Queued;
  double progress = 0.0;  // [0, 1]
  std::string stage;
  std::string error;                       // failed: why
  std::optional<int> version;              // succeeded: the version published
  std::string created, started, finished;  // ISO-8601 UTC; empty until it happens
};

using JobProgress = std::function<void(double fraction, const std::string& stage)>;
// Returns the version published; throws to fail the job (the message becomes its error).
using JobWork = std::function<int(const JobProgress& progress)>;

class JobCancelled : public std::runtime_error {
 public:
  JobCancelled() : std::runtime_error("cancelled: the service is shutting down") {}
};

// submit() past the bound on jobs waiting (queued or running).
class JobQueueFull : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class JobManager {
 public:
  // on_success runs on the job thread after the work returned (serve the new version).
  // records_file: where the jobs are kept across restarts ("" : in memory only).
  explicit JobManager(std::size_t max_kept, std::function<void(const JobInfo&)> on_success = {},
                      std::string records_file = "");
  ~JobManager();
  JobManager(const JobManager&) = delete;
  JobManager& operator=(const JobManager&) = delete;

  // Throws JobQueueFull when max_waiting jobs are queued or running already (a client posting
  // jobs in a loop would otherwise queue hours of training), runtime_error when stopping.
  JobInfo submit(const std::string& kind, const std::string& model, JobWork work);
  void setMaxWaiting(std::size_t n);
  std::optional<JobInfo> get(const std::string& id) const;
  std::map<std::string, int> countByState() const;
  // Cancels the running job at its next progress report, fails the queued ones, joins.
  void shutdown();

 private:
  void run();
  void forget();  // mutex_ held: drop the oldest finished jobs beyond max_kept_
  void load();    // at start: the jobs of earlier runs
  void save();    // mutex_ held: write the records file

  const std::size_t max_kept_;
  std::size_t max_waiting_ = static_cast<std::size_t>(-1);
  const std::string records_file_;
  std::function<void(const JobInfo&)> on_success_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::map<std::string, JobInfo> jobs_;
  std::deque<std::string> order_;  // ids, oldest first
  std::deque<std::pair<std::string, JobWork>> queue_;
  bool stopping_ = false;
  std::uint64_t next_ = 1;
  std::string prefix_;  // distinguishes ids of different runs of the service
  std::thread thread_;
};

}  // namespace drcmpc::service
