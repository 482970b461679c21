#include "service/worker_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "service/worker_protocol.h"

namespace drcmpc::service {

std::string selfExecutable() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot read /proc/self/exe");
  return std::string(buf, static_cast<std::size_t>(n));
}

WorkerProcess::WorkerProcess(std::vector<std::string> argv) : argv_(std::move(argv)) {}

WorkerProcess::~WorkerProcess() { stop(); }

void WorkerProcess::start() {
  if (running()) return;
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    throw std::runtime_error(std::string("worker: socketpair: ") + std::strerror(errno));
  // Everything the child needs is made before fork: after it, only async-signal-safe calls.
  std::vector<std::string> args = argv_;
  args.push_back("--planner-worker-fd");
  args.push_back(std::to_string(sv[1]));
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(sv[0]);
    ::close(sv[1]);
    throw std::runtime_error(std::string("worker: fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::fcntl(sv[1], F_SETFD, 0);  // the worker's end survives exec
    ::dup2(2, 1);                // MUMPS and Ipopt print to stdout: keep the service's clean
    ::execv(cargs[0], cargs.data());
    ::_exit(127);
  }
  ::close(sv[1]);
  fd_ = sv[0];
  pid_ = pid;
}

std::optional<std::string> WorkerProcess::exchange(const std::string& request) {
  std::string reply;
  if (running() && writeFrame(fd_, request) && readFrame(fd_, reply)) return reply;
  reap();
  return std::nullopt;
}

void WorkerProcess::reap() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (pid_ <= 0) return;
  int status = 0;
  ::waitpid(pid_, &status, 0);
  last_exit_ = WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status))
                                   : "exit " + std::to_string(WEXITSTATUS(status));
  pid_ = -1;
}

void WorkerProcess::stop(int grace_ms) {
  if (fd_ >= 0) {
    ::close(fd_);  // the worker reads EOF and exits
    fd_ = -1;
  }
  if (pid_ <= 0) return;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(grace_ms);
  int status = 0;
  while (::waitpid(pid_, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > until) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  pid_ = -1;
}

}  // namespace drcmpc::service
