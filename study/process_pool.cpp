#include "study/process_pool.h"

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
#include <vector>

namespace drcmpc {
namespace {

bool writeAll(int fd, const void* data, size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<size_t>(w);
  }
  return true;
}

bool readAll(int fd, void* data, size_t n) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    const ssize_t r = ::read(fd, p, n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    p += r;
    n -= static_cast<size_t>(r);
  }
  return true;
}

// Result frames: uint8 ok, uint64 length, then the bytes. Tasks go the other way as int32.
constexpr size_t kHeader = sizeof(std::uint8_t) + sizeof(std::uint64_t);

[[noreturn]] void childLoop(int task_fd, int result_fd,
                            const std::function<std::string(int)>& task) {
  for (;;) {
    std::int32_t n = -1;
    if (!readAll(task_fd, &n, sizeof n) || n < 0) ::_exit(0);
    std::uint8_t ok = 1;
    std::string body;
    try {
      body = task(n);
    } catch (const std::exception& e) {
      ok = 0;
      body = e.what();
    } catch (...) {
      ok = 0;
      body = "unknown exception";
    }
    const std::uint64_t length = body.size();
    if (!writeAll(result_fd, &ok, sizeof ok) || !writeAll(result_fd, &length, sizeof length) ||
        !writeAll(result_fd, body.data(), body.size()))
      ::_exit(3);  // the parent is gone
  }
}

struct Worker {
  pid_t pid = -1;
  int task_fd = -1, result_fd = -1;
  int busy = -1;  // the task it runs, -1 when idle
  std::string buffer;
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

}  // namespace

void runInProcesses(int count, int workers, const std::function<std::string(int)>& task,
                    const std::function<void(int, bool, const std::string&)>& on_result) {
  if (count <= 0) return;
  workers = std::max(1, std::min(workers, count));
  std::vector<Worker> pool(static_cast<size_t>(workers));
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

  int next = 0, finished = 0;
  auto assign = [&](Worker& w) {
    if (next >= count) {
      const std::int32_t stop = -1;
      writeAll(w.task_fd, &stop, sizeof stop);
      closeFd(w.task_fd);
      return;
    }
    const std::int32_t n = next++;
    w.busy = n;
    // A worker that cannot take it has died: its result pipe reports EOF, and the task fails.
    writeAll(w.task_fd, &n, sizeof n);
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
        char buf[65536];
        const ssize_t r = ::read(w.result_fd, buf, sizeof buf);
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) {  // the worker is gone
          const int lost = w.busy;
          const std::string why = reap(w);
          if (lost >= 0) {
            ++finished;
            on_result(lost, false, "worker process " + why + " during the run");
            if (next < count) {
              spawn(w);
              assign(w);
            }
          }
          continue;
        }
        w.buffer.append(buf, static_cast<size_t>(r));
        while (w.buffer.size() >= kHeader) {
          std::uint8_t ok;
          std::uint64_t length;
          std::memcpy(&ok, w.buffer.data(), sizeof ok);
          std::memcpy(&length, w.buffer.data() + sizeof ok, sizeof length);
          if (w.buffer.size() < kHeader + length) break;
          const std::string body = w.buffer.substr(kHeader, length);
          w.buffer.erase(0, kHeader + length);
          const int n = w.busy;
          w.busy = -1;
          ++finished;
          on_result(n, ok != 0, body);
          assign(w);
        }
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

}  // namespace drcmpc
