#include "io/fork_pool.h"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace drcmpc {
namespace {

// Frames on a worker's pipe: int32 index, uint8 ok, uint64 length, then the bytes.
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

void sendFrame(int fd, std::int32_t index, bool ok, const std::string& body) {
  const std::uint8_t flag = ok ? 1 : 0;
  const std::uint64_t length = body.size();
  if (!writeAll(fd, &index, sizeof index) || !writeAll(fd, &flag, sizeof flag) ||
      !writeAll(fd, &length, sizeof length) || !writeAll(fd, body.data(), body.size()))
    ::_exit(3);  // the parent is gone; nothing to report to
}

struct Worker {
  pid_t pid = -1;
  int fd = -1;
  std::string buffer;  // bytes read, not yet a whole frame
  bool open = true;
};

// Takes complete frames off w.buffer.
template <typename F>
void drainFrames(Worker& w, F&& onFrame) {
  constexpr size_t header = sizeof(std::int32_t) + sizeof(std::uint8_t) + sizeof(std::uint64_t);
  while (w.buffer.size() >= header) {
    std::int32_t index;
    std::uint8_t ok;
    std::uint64_t length;
    std::memcpy(&index, w.buffer.data(), sizeof index);
    std::memcpy(&ok, w.buffer.data() + sizeof index, sizeof ok);
    std::memcpy(&length, w.buffer.data() + sizeof index + sizeof ok, sizeof length);
    if (w.buffer.size() < header + length) return;
    onFrame(index, ok != 0, w.buffer.substr(header, length));
    w.buffer.erase(0, header + length);
  }
}

}  // namespace

int coreCount() { return std::max(1, static_cast<int>(std::thread::hardware_concurrency())); }

std::vector<std::string> forkMap(int count, int workers,
                                 const std::function<std::string(int)>& task,
                                 const std::function<void(int, int)>& progress) {
  std::vector<std::string> results(static_cast<size_t>(std::max(0, count)));
  if (count <= 0) return results;
  workers = std::max(1, std::min(workers, count));
  if (workers == 1) {
    for (int n = 0; n < count; ++n) {
      results[static_cast<size_t>(n)] = task(n);
      if (progress) progress(n + 1, count);
    }
    return results;
  }

  std::vector<Worker> pool(static_cast<size_t>(workers));
  for (int k = 0; k < workers; ++k) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid == 0) {
      ::close(fds[0]);
      for (const Worker& other : pool)
        if (other.fd >= 0) ::close(other.fd);
      for (int n = k; n < count; n += workers) {
        try {
          sendFrame(fds[1], n, true, task(n));
        } catch (const std::exception& e) {
          sendFrame(fds[1], n, false, e.what());
          ::_exit(1);
        } catch (...) {
          sendFrame(fds[1], n, false, "unknown exception");
          ::_exit(1);
        }
      }
      ::close(fds[1]);
      ::_exit(0);  // no atexit handlers or static destructors of the parent's state
    }
    ::close(fds[1]);
    pool[static_cast<size_t>(k)].pid = pid;
    pool[static_cast<size_t>(k)].fd = fds[0];
  }

  int done = 0;
  std::string failure;
  auto finish = [&]() {
    for (Worker& w : pool) {
      if (w.fd >= 0) ::close(w.fd);
      w.fd = -1;
      if (w.pid > 0) {
        if (!failure.empty()) ::kill(w.pid, SIGKILL);
        int status = 0;
        while (::waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
        }
        if (failure.empty() && !(WIFEXITED(status) && WEXITSTATUS(status) == 0))
          failure =
              "worker process " + std::to_string(w.pid) +
              (WIFSIGNALED(status) ? " killed by signal " + std::to_string(WTERMSIG(status))
                                   : " exited with status " + std::to_string(WEXITSTATUS(status)));
        w.pid = -1;
      }
    }
  };
  while (failure.empty()) {
    std::vector<pollfd> fds;
    std::vector<Worker*> who;
    for (Worker& w : pool)
      if (w.open) {
        fds.push_back({w.fd, POLLIN, 0});
        who.push_back(&w);
      }
    if (fds.empty()) break;
    if (::poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      failure = std::string("poll: ") + std::strerror(errno);
      break;
    }
    for (size_t k = 0; k < fds.size(); ++k) {
      if (!(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[65536];
      const ssize_t r = ::read(fds[k].fd, buf, sizeof buf);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) {
        who[k]->open = false;
        continue;
      }
      who[k]->buffer.append(buf, static_cast<size_t>(r));
      drainFrames(*who[k], [&](std::int32_t index, bool ok, std::string body) {
        if (!ok) {
          failure = "task " + std::to_string(index) + ": " + body;
          return;
        }
        results[static_cast<size_t>(index)] = std::move(body);
        ++done;
        if (progress) progress(done, count);
      });
    }
  }
  finish();
  if (failure.empty() && done != count)
    failure = std::to_string(count - done) + " task(s) returned no result";
  if (!failure.empty()) throw std::runtime_error(failure);
  return results;
}

}  // namespace drcmpc
