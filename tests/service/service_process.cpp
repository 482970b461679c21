#include "service_process.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace drcmpc::test {
namespace fs = std::filesystem;
using nlohmann::json;

std::string serviceBinary() { return DRCMPC_SERVICE_BIN; }
std::string cliBinary() { return DRCMPC_CLI_BIN; }
std::string clientBinary() { return DRCMPC_CLIENT_BIN; }
std::string sourceDir() { return DRCMPC_SOURCE_DIR; }
std::string loopbackProfile() { return sourceDir() + "/config/dds/loopback.xml"; }

std::unique_ptr<ServiceProcess> startWithDds(ServiceOptions options) {
  options.dds = true;
  auto svc = std::make_unique<ServiceProcess>(options);
  svc->start();
  return svc;
}

namespace {

std::string readWhole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

pid_t spawn(const std::vector<std::string>& argv, const std::string& out_path,
            const std::string& err_path) {
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    // A test (or benchmark) that dies takes its service down with it (SIGTERM: gracefully).
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (!out_path.empty()) {
      const int fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
    }
    if (!err_path.empty()) {
      const int fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      ::dup2(fd, 2);
    }
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  return pid;
}

int exitStatus(int status, bool* by_signal) {
  if (WIFSIGNALED(status)) {
    if (by_signal) *by_signal = true;
    return 128 + WTERMSIG(status);
  }
  return WEXITSTATUS(status);
}

}  // namespace

int runCommand(const std::vector<std::string>& argv, std::string* out, std::string* err) {
  char tmpl[] = "/tmp/drcmpc-cmd-XXXXXX";
  const int fd = ::mkstemp(tmpl);
  ::close(fd);
  char err_tmpl[] = "/tmp/drcmpc-cmd-err-XXXXXX";
  if (err) ::close(::mkstemp(err_tmpl));
  const pid_t pid = spawn(argv, tmpl, err ? err_tmpl : "");
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (out) *out = readWhole(tmpl);
  ::unlink(tmpl);
  if (err) {
    *err = readWhole(err_tmpl);
    ::unlink(err_tmpl);
  }
  return exitStatus(status, nullptr);
}

ServiceProcess::ServiceProcess(ServiceOptions options) : options_(std::move(options)) {
  char tmpl[] = "/tmp/drcmpc-service-test-XXXXXX";
  if (!::mkdtemp(tmpl)) throw std::runtime_error("mkdtemp failed");
  dir_ = tmpl;
  domain_ = options_.domain;
  // Tests run in parallel and two services on one domain would answer each other's clients:
  // take a domain whose lock file no live process holds (flock dies with its holder).
  for (int k = 0; domain_ < 0 && k < 100; ++k) {
    const int candidate = 100 + static_cast<int>((::getpid() + k) % 100);  // domains 100..199
    const std::string lock = "/tmp/drcmpc-test-dds-domain-" + std::to_string(candidate) + ".lock";
    const int fd = ::open(lock.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (fd >= 0 && ::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      domain_ = candidate;
      domain_lock_ = fd;
    } else if (fd >= 0) {
      ::close(fd);
    }
  }
  if (domain_ < 0) throw std::runtime_error("no free DDS domain for the test");
  std::string out;
  if (runCommand({cliBinary(), "fixture-model", "--out", dir_ + "/fixture.json"}, &out) != 0)
    throw std::runtime_error("drcmpc fixture-model failed: " + out);
  json config = {
      {"http",
       {{"host", "127.0.0.1"},
        {"port", 0},
        {"threads", 24},
        {"token", options_.token ? json(*options_.token) : json(nullptr)}}},
      {"dds", {{"enabled", options_.dds}, {"domain", domain_}, {"profile", loopbackProfile()}}},
      {"models", {{"store", "store"}, {"default", "fixture"}, {"seed_file", "fixture.json"}}},
      {"log", {{"dir", "log"}, {"rotate_bytes", options_.rotate_bytes}}},
      {"workers", options_.workers},
      {"queue_capacity", options_.queue_capacity},
      {"planner_config", sourceDir() + "/config/planner.json"},
      {"dashboard_dir", options_.dashboard_dir},
      {"training_base_dir", sourceDir() + "/config/train"},
      {"training_files_dir", sourceDir() + "/config"}};
  // The service tests record every response they receive, one file per service
  // (tests/service/openapi_validate.cjs checks them all against service/openapi.json).
  if (const char* capture = std::getenv("DRCMPC_TEST_HTTP_CAPTURE_DIR"); capture && *capture) {
    fs::create_directories(capture);
    config["http"]["capture_file"] =
        (fs::path(capture) / (fs::path(dir_).filename().string() + ".jsonl")).string();
  }
  if (options_.max_cpu_time) {
    json planner = json::parse(std::ifstream(sourceDir() + "/config/planner.json"));
    planner["solver"]["max_cpu_time"] = *options_.max_cpu_time;
    std::ofstream(dir_ + "/planner.json") << planner.dump(2) << "\n";
    config["planner_config"] = dir_ + "/planner.json";
  }
  config.merge_patch(options_.extra);
  std::ofstream(configPath()) << config.dump(2) << "\n";
}

ServiceProcess::~ServiceProcess() {
  if (running()) kill9();
  std::error_code ec;
  fs::remove_all(dir_, ec);
  if (domain_lock_ >= 0) ::close(domain_lock_);
}

void ServiceProcess::start(std::chrono::seconds timeout) {
  const std::string ready = dir_ + "/ready.json";
  fs::remove(ready);
  pid_ = spawn({serviceBinary(), "--config", configPath(), "--ready-file", ready}, "",
               dir_ + "/stderr.txt");
  ended_by_signal_ = false;
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!fs::exists(ready)) {
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      throw std::runtime_error("drcmpc-service exited at start (status " +
                               std::to_string(exitStatus(status, nullptr)) + "): " + stderrText());
    }
    if (std::chrono::steady_clock::now() > until) {
      kill9();
      throw std::runtime_error("drcmpc-service did not start: " + stderrText());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  port_ = json::parse(readWhole(ready))["http_port"].get<int>();
  // The ready file is written after the port is bound; wait until requests are answered.
  while (rawHttp(port_, "GET /v1/health HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n",
                 std::chrono::milliseconds(2000))
             .status != 200) {
    if (std::chrono::steady_clock::now() > until) {
      kill9();
      throw std::runtime_error("drcmpc-service does not answer /v1/health: " + stderrText());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void ServiceProcess::signal(int sig) const {
  if (pid_ > 0) ::kill(pid_, sig);
}

int ServiceProcess::wait() {
  if (pid_ <= 0) return -1;
  int status = 0;
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
  bool by_signal = false;
  const int code = exitStatus(status, &by_signal);
  if (by_signal) {
    ended_by_signal_ = true;
    // A participant killed by a signal leaves its shared-memory files behind.
    if (options_.dds) runCommand({"/usr/bin/fastdds", "shm", "clean"});
  }
  return code;
}

int ServiceProcess::stop(int sig) {
  signal(sig);
  return wait();
}

void ServiceProcess::kill9() {
  signal(SIGKILL);
  wait();
}

std::string ServiceProcess::stderrText() const { return readWhole(dir_ + "/stderr.txt"); }

std::vector<json> readLogLines(const std::string& log_dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(log_dir))
    if (e.path().extension() == ".jsonl") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<json> out;
  for (const auto& f : files) {
    const std::string text = readWhole(f.string());
    std::size_t pos = 0;
    for (std::size_t nl; (nl = text.find('\n', pos)) != std::string::npos; pos = nl + 1)
      out.push_back(json::parse(text.substr(pos, nl - pos)));
  }
  return out;
}

RawReply rawHttp(int port, const std::string& bytes, std::chrono::milliseconds timeout) {
  RawReply r;
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return r;
  }
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;  // the server may answer (413) and close before reading everything
    sent += static_cast<std::size_t>(n);
  }
  // No shutdown(SHUT_WR) here: httplib checks the peer is still alive before it writes, and a
  // half-closed connection reads as gone, so the answer would never come.
  std::string in;
  const auto until = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        until - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) break;
    char buf[65536];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    in.append(buf, static_cast<std::size_t>(n));
    // One response is enough: stop once the body announced by Content-Length is complete.
    const auto end = in.find("\r\n\r\n");
    if (end != std::string::npos) {
      const auto cl = in.find("Content-Length: ");
      if (cl != std::string::npos && cl < end) {
        const std::size_t len = std::stoul(in.substr(cl + 16));
        if (in.size() >= end + 4 + len) break;
      }
    }
  }
  ::close(fd);
  if (in.rfind("HTTP/1.1 ", 0) != 0) return r;
  r.status = std::stoi(in.substr(9, 3));
  const auto end = in.find("\r\n\r\n");
  r.headers = in.substr(0, end);
  if (end != std::string::npos) r.body = in.substr(end + 4);
  const auto cl = r.headers.find("Content-Length: ");
  if (cl != std::string::npos) r.body = r.body.substr(0, std::stoul(r.headers.substr(cl + 16)));
  return r;
}

}  // namespace drcmpc::test
