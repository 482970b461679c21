#pragma once
// One planner process (service/planner_worker.h) seen from the service: started with fork+exec
// (the service is multithreaded, so the child does nothing but exec), talked to over a socket
// pair, restarted when it dies. Not io/process_pool.h's batch pool, which forks without exec
// from a single-threaded parent and runs a fixed list of tasks: this one serves requests for
// the service's life.
#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace drcmpc::service {

class WorkerProcess {
 public:
  // argv: the worker command line without its socket argument (appended as the last two
  // arguments: --planner-worker-fd N).
  explicit WorkerProcess(std::vector<std::string> argv);
  ~WorkerProcess();
  WorkerProcess(const WorkerProcess&) = delete;
  WorkerProcess& operator=(const WorkerProcess&) = delete;

  // Throws std::runtime_error when the process cannot be made.
  void start();
  // One request frame out, its response frame back; nullopt when the worker died on the way
  // (it is reaped; the next exchange needs start()).
  std::optional<std::string> exchange(const std::string& request);
  // Closes the socket and waits for the worker to exit (kills it after grace_ms).
  void stop(int grace_ms = 5000);

  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  // How the last worker ended ("exit 0", "signal 6"), for messages.
  const std::string& lastExit() const { return last_exit_; }

 private:
  void reap();

  std::vector<std::string> argv_;
  pid_t pid_ = -1;
  int fd_ = -1;
  std::string last_exit_;
};

// The path of this executable (/proc/self/exe), to start workers of the same build.
std::string selfExecutable();

}  // namespace drcmpc::service
