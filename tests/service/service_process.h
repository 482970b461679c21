#pragma once
// The real drcmpc-service, started by a test as a separate process: a temporary folder with its
// configuration, model store and response log; the default model seeded from a fixture model
// file made by `drcmpc fixture-model --out`; HTTP on a free loopback port (the service binds
// port 0 and writes it to a ready file). The destructor kills a service still running (and
// cleans Fast DDS shared memory if a signal ended it) and removes the folder. With
// DRCMPC_TEST_HTTP_CAPTURE_DIR set (ctest sets it for the service tests), the service records
// every response it sends to a file of its own there (http.capture_file), which
// tests/service/openapi_validate.cjs checks against service/openapi.json.
#include <sys/types.h>

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace drcmpc::test {

// The largest solver.max_cpu_time the service accepts: a per-solve deadline that no solve of a
// test reaches, however loaded the machine.
constexpr double kNoSolveDeadline = 3600.0;

struct ServiceOptions {
  bool dds = false;
  int domain = -1;  // -1: a domain no other test on this machine holds (tests run in parallel)
  int workers = 2;
  int queue_capacity = 64;
  std::optional<std::string> token;
  std::size_t rotate_bytes = 16u << 20;
  std::string dashboard_dir;  // "" : none
  // Set: the service plans with config/planner.json but this solver.max_cpu_time [s]. The
  // default (0.5 s) is wall-clock, so on a loaded machine a solve can end at the deadline
  // instead of converging; a test that requires `solved`, or the same plan as a deadline-free
  // local run, sets kNoSolveDeadline so that its outcome does not depend on the load.
  std::optional<double> max_cpu_time;
  nlohmann::json extra = nlohmann::json::object();  // merged into the configuration last
};

// options with max_cpu_time = kNoSolveDeadline.
inline ServiceOptions withoutSolveDeadline(ServiceOptions options = {}) {
  options.max_cpu_time = kNoSolveDeadline;
  return options;
}

class ServiceProcess {
 public:
  explicit ServiceProcess(ServiceOptions options = {});
  ~ServiceProcess();
  ServiceProcess(const ServiceProcess&) = delete;
  ServiceProcess& operator=(const ServiceProcess&) = delete;

  // Starts the process and waits until /v1/health answers (throws after the timeout, with the
  // service's stderr in the message). Can be called again after stop() or kill9().
  void start(std::chrono::seconds timeout = std::chrono::seconds(60));
  // Sends sig and waits; returns the exit status, or 128 + signal if a signal ended it.
  int stop(int sig = 15);
  // kill -9, wait, clean Fast DDS shared memory.
  void kill9();
  // Sends a signal without waiting.
  void signal(int sig) const;
  // Waits for the process to end; the exit status as stop() returns it.
  int wait();

  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  int port() const { return port_; }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  int domain() const { return domain_; }
  const std::string& dir() const { return dir_; }
  std::string logDir() const { return dir_ + "/log"; }
  std::string storeDir() const { return dir_ + "/store"; }
  std::string configPath() const { return dir_ + "/service.json"; }
  std::string stderrText() const;

 private:
  ServiceOptions options_;
  std::string dir_;
  int domain_ = 0;
  pid_t pid_ = -1;
  int port_ = 0;
  bool ended_by_signal_ = false;
  int domain_lock_ = -1;  // flock on /tmp/drcmpc-test-dds-domain-N.lock while this test uses N
};

// A service with DDS on (on its own domain, with the Fast DDS loopback profile), started.
std::unique_ptr<ServiceProcess> startWithDds(ServiceOptions options = {});

// Every complete line of every response-log file in dir, in file order.
std::vector<nlohmann::json> readLogLines(const std::string& log_dir);

// One raw HTTP/1.1 exchange on a fresh connection (for what a well-behaved client library
// cannot send: other methods, broken syntax, lying headers). Returns the status (0 if there was
// no answer) and the body.
struct RawReply {
  int status = 0;
  std::string headers;
  std::string body;
};
RawReply rawHttp(int port, const std::string& bytes,
                 std::chrono::milliseconds timeout = std::chrono::milliseconds(10000));

// Runs a command (argv[0] a path), returns its exit status and captures stdout (and stderr when
// err is given; else it goes to the test's stderr).
int runCommand(const std::vector<std::string>& argv, std::string* out = nullptr,
               std::string* err = nullptr);

// Binaries and folders of this build and source tree.
std::string serviceBinary();
std::string cliBinary();
std::string clientBinary();
std::string sourceDir();
// The Fast DDS profile of every DDS participant in the tests: loopback only, no multicast.
std::string loopbackProfile();

}  // namespace drcmpc::test
