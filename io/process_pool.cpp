#include "io/process_pool.h"

#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "io/fd_io.h"

namespace drcmpc {
namespace {

// Tasks go to a child as an int32 index (-1: stop); results come back as one frame each: a
// byte ok (1) or failed (0), then the body.
constexpr std::uint32_t kMaxResultBytes = 1u << 30;

[[noreturn]] void childLoop(int task_fd, int result_fd,
                            const std::function<std::string(int)>& task) {
  for (;;) {
    std::int32_t n = -1;
    if (!readAll(task_fd, &n, sizeof n) || n < 0) ::_exit(0);
    std::string frame(1, '\1');
    try {
      frame += task(n);
    } catch (const std::exception& e) {
      frame = std::string(1, '\0') + e.what();
    } catch (...) {
      frame = std::string(1, '\0') + "unknown exception";
    }
    if (!writeFrame(result_fd, frame)) ::_exit(3);  // the parent is gone
  }
}

struct Worker {
  pid_t pid = -1;
  int task_fd = -1, result_fd = -1;
  int busy = -1;  // the task it runs, -1 when idle
};

void closeFd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

std::string reap(Worker& w) {
  closeFd(w.task_fd);
  closeFd(w.result_fd);
  int status = 0;
  while (w.pid > 0 && ::waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
  }
  const std::string why = WIFSIGNALED(status)
                              ? "killed by signal " + std::to_string(WTERMSIG(status))
                              : "exited with status " + std::to_string(WEXITSTATUS(status));
  w.pid = -1;
  return why;
}

// Which task each worker gets next.
class TaskQueue {
 public:
  TaskQueue(int count, int workers, Schedule schedule)
      : count_(count), workers_(workers), schedule_(schedule) {
    if (schedule == Schedule::Fixed)
      for (int k = 0; k < workers; ++k) next_of_.push_back(k);
  }
  bool hasTaskFor(int worker) const {
    return (schedule_ == Schedule::Fixed ? next_of_[static_cast<size_t>(worker)] : next_) < count_;
  }
  // -1 when none is left for this worker.
  int take(int worker) {
    if (!hasTaskFor(worker)) return -1;
    if (schedule_ == Schedule::NextIdle) return next_++;
    int& n = next_of_[static_cast<size_t>(worker)];
    const int task = n;
    n += workers_;
    return task;
  }

 private:
  int count_, workers_;
  Schedule schedule_;
  int next_ = 0;
  std::vector<int> next_of_;
};

}  // namespace

int coreCount() { return std::max(1, static_cast<int>(std::thread::hardware_concurrency())); }

void runInProcesses(int count, int workers, const std::function<std::string(int)>& task,
                    const std::function<void(int, bool, const std::string&)>& on_result,
                    Schedule schedule) {
  if (count <= 0) return;
  workers = std::max(1, std::min(workers, count));
  std::vector<Worker> pool(static_cast<size_t>(workers));
  TaskQueue queue(count, workers, schedule);
  const pid_t parent = ::getpid();

  auto spawn = [&](Worker& w) {
    int to_child[2], from_child[2];
    if (::pipe(to_child) != 0 || ::pipe(from_child) != 0)
      throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(0);  // the parent died before prctl took effect
      for (Worker& other : pool) {
        closeFd(other.task_fd);
        closeFd(other.result_fd);
      }
      ::close(to_child[1]);
      ::close(from_child[0]);
      childLoop(to_child[0], from_child[1], task);
    }
    ::close(to_child[0]);
    ::close(from_child[1]);
    w = Worker{};
    w.pid = pid;
    w.task_fd = to_child[1];
    w.result_fd = from_child[0];
  };
  // A broken pipe to a dead worker must be an error to handle, not a signal that kills us.
  struct sigaction ignore {
  }, old{};
  ignore.sa_handler = SIG_IGN;
  ::sigaction(SIGPIPE, &ignore, &old);

  int finished = 0;
  auto assign = [&](Worker& w) {
    const std::int32_t n = queue.take(static_cast<int>(&w - pool.data()));
    w.busy = n;
    // A worker that cannot take it has died: its result pipe reports EOF, and the task fails.
    writeAll(w.task_fd, &n, sizeof n);
    if (n < 0) closeFd(w.task_fd);
  };
  try {
    for (Worker& w : pool) {
      spawn(w);
      assign(w);
    }
    while (finished < count) {
      std::vector<pollfd> fds;
      std::vector<Worker*> who;
      for (Worker& w : pool)
        if (w.result_fd >= 0) {
          fds.push_back({w.result_fd, POLLIN, 0});
          who.push_back(&w);
        }
      if (fds.empty()) throw std::runtime_error("process pool: no worker left");
      if (::poll(fds.data(), fds.size(), -1) < 0) {
        if (errno == EINTR) continue;
        throw std::runtime_error(std::string("poll: ") + std::strerror(errno));
      }
      for (size_t k = 0; k < fds.size(); ++k) {
        if (!(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        Worker& w = *who[k];
        std::string frame;
        // The child writes a whole frame at once, so this read does not wait on other workers.
        if (!readFrame(w.result_fd, frame, kMaxResultBytes) || frame.empty()) {
          const int lost = w.busy;  // the worker is gone
          const std::string why = reap(w);
          if (lost >= 0) {
            ++finished;
            on_result(lost, false, "worker process " + why + " during the run");
            if (queue.hasTaskFor(static_cast<int>(&w - pool.data()))) {
              spawn(w);
              assign(w);
            }
          }
          continue;
        }
        const int n = w.busy;
        w.busy = -1;
        ++finished;
        on_result(n, frame[0] == '\1', frame.substr(1));
        assign(w);
      }
    }
  } catch (...) {
    for (Worker& w : pool)
      if (w.pid > 0) {
        ::kill(w.pid, SIGKILL);
        reap(w);
      }
    ::sigaction(SIGPIPE, &old, nullptr);
    throw;
  }
  for (Worker& w : pool)
    if (w.pid > 0) reap(w);
  ::sigaction(SIGPIPE, &old, nullptr);
}

std::vector<std::string> forkMap(int count, int workers,
                                 const std::function<std::string(int)>& task,
                                 const std::function<void(int, int)>& progress) {
  std::vector<std::string> results(static_cast<size_t>(std::max(0, count)));
  if (workers <= 1) {
    for (int n = 0; n < count; ++n) {
      results[static_cast<size_t>(n)] = task(n);
      if (progress) progress(n + 1, count);
    }
    return results;
  }
  int done = 0;
  runInProcesses(
      count, workers, task,
      [&](int n, bool ok, const std::string& body) {
        if (!ok) throw std::runtime_error("task " + std::to_string(n) + ": " + body);
        results[static_cast<size_t>(n)] = body;
        if (progress) progress(++done, count);
      },
      Schedule::Fixed);
  return results;
}

}  // namespace drcmpc
