// drcmpc-service --config config/service.json [--ready-file PATH]
// Serves plans over HTTP and DDS until SIGINT or SIGTERM, then shuts down gracefully (exit 0).
#include <malloc.h>
#include <pthread.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>

#include "io/json_field_error.h"
#include "io/model_json.h"
#include "service/planner_worker.h"
#include "service/service.h"
#include "service/token_file.h"
#include "service/training_worker.h"

using namespace drcmpc;

namespace {

const char* kHelp = R"(drcmpc-service - the DRCMPC planning service (HTTP/JSON and Fast DDS)

Usage:
  drcmpc-service --config CONFIG.json [--ready-file PATH] [--token-file PATH]
      CONFIG.json: see config/service.json and docs/service.md.
      --ready-file: once serving, write {"http_port": P, "pid": N} to PATH (atomically); for
      scripts and tests that start the service on port 0.
      --token-file: when CONFIG.json sets no http.token, use the token in PATH, written there
      (readable by its owner only) on first use.
  drcmpc-service --help | --version
Exit status: 0 after a graceful shutdown (SIGINT/SIGTERM), 2 for a bad configuration or
start-up failure.
)";

[[noreturn]] void usage(const std::string& why) {
  std::fprintf(stderr, "drcmpc-service: %s\n(see drcmpc-service --help)\n", why.c_str());
  std::exit(2);
}

}  // namespace

// The hidden mode of a planner process (service/planner_worker.h), started by the service:
// --planner-worker-fd N --planner-config P --store S --parent-pid P [--warm-model name@version].
int workerMain(int argc, char** argv) {
  service::PlannerWorkerSetup setup;
  for (int k = 1; k + 1 < argc; k += 2) {
    const std::string a = argv[k], v = argv[k + 1];
    if (a == "--planner-worker-fd")
      setup.fd = std::atoi(v.c_str());
    else if (a == "--planner-config")
      setup.planner_config = v;
    else if (a == "--store")
      setup.store_root = v;
    else if (a == "--warm-model")
      setup.warm_model = v;
    else if (a == "--parent-pid")
      setup.parent_pid = std::atoi(v.c_str());
  }
  try {
    return service::runPlannerWorker(setup);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drcmpc-service worker: %s\n", e.what());
    return 2;
  }
}

// The hidden mode of a training process (service/training_worker.h), started for each job:
// --training-worker-fd N --store S --parent-pid P.
int trainingMain(int argc, char** argv) {
  int fd = -1, parent = 0;
  std::string store;
  for (int k = 1; k + 1 < argc; k += 2) {
    if (std::strcmp(argv[k], "--training-worker-fd") == 0) fd = std::atoi(argv[k + 1]);
    if (std::strcmp(argv[k], "--store") == 0) store = argv[k + 1];
    if (std::strcmp(argv[k], "--parent-pid") == 0) parent = std::atoi(argv[k + 1]);
  }
  return service::runTrainingWorker(fd, store, parent);
}

int main(int argc, char** argv) {
  for (int k = 1; k < argc; ++k) {
    if (std::strcmp(argv[k], "--planner-worker-fd") == 0) return workerMain(argc, argv);
    if (std::strcmp(argv[k], "--training-worker-fd") == 0) return trainingMain(argc, argv);
  }
  std::string config_path, ready_file, token_file;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--help" || a == "-h") {
      std::fputs(kHelp, stdout);
      return 0;
    }
    if (a == "--version") {
      std::printf("drcmpc-service %s\n", DRCMPC_VERSION);
      return 0;
    }
    const bool valued = a == "--config" || a == "--ready-file" || a == "--token-file";
    if (valued && k + 1 < argc) {
      (a == "--config" ? config_path : a == "--ready-file" ? ready_file : token_file) = argv[++k];
      continue;
    }
    usage(valued ? a + " needs a value" : "unknown argument " + a);
  }
  if (config_path.empty()) usage("--config CONFIG.json is required");

  // The serving process builds and drops request-sized buffers (bodies up to
  // http.body_limit_bytes, responses of megabytes) on many threads. glibc's sliding mmap
  // threshold rose to 32 MiB after the first freed megabyte, so later buffers stayed in its
  // arenas (one per thread, up to 8 per core), and 16 rejected 1 MB bodies at once left
  // hundreds of megabytes resident. A fixed threshold returns each large buffer when it is
  // freed; few arenas keep what the gate's malloc_trim must go through small.
  mallopt(M_MMAP_THRESHOLD, 128 * 1024);
  mallopt(M_ARENA_MAX, 4);

  // Block the stop signals in every thread (threads inherit the mask) and take them in one
  // thread with sigwait, where stopping the service is safe (no async-signal restrictions).
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);  // a client that hangs up must not kill the service

  std::unique_ptr<service::Service> svc;
  try {
    service::ServiceConfig config = service::loadServiceConfigFile(config_path);
    if (!config.http.token && !token_file.empty()) {
      config.http.token = service::loadOrCreateToken(token_file);
      std::fprintf(stderr,
                   "drcmpc-service: no http.token configured; training and activation need "
                   "'Authorization: Bearer <the token in %s>'\n",
                   token_file.c_str());
    }
    svc = std::make_unique<service::Service>(std::move(config));
  } catch (const FieldError& e) {
    std::fprintf(stderr, "drcmpc-service: configuration %s: %s\n", config_path.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drcmpc-service: cannot start: %s\n", e.what());
    return 2;
  }

  std::atomic<bool> done{false};
  std::thread signals([&] {
    int sig = 0;
    sigwait(&stop_signals, &sig);
    if (done) return;
    std::fprintf(stderr, "drcmpc-service: %s, shutting down\n", strsignal(sig));
    // Repeated: a stop that lands before the server started listening would otherwise be lost.
    while (!done) {
      svc->requestStop();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });

  if (!ready_file.empty()) {
    try {
      writeFileAtomically(ready_file, "{\"http_port\": " + std::to_string(svc->httpPort()) +
                                          ", \"pid\": " + std::to_string(::getpid()) + "}\n");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "drcmpc-service: --ready-file: %s\n", e.what());
    }
  }
  std::fprintf(stderr, "drcmpc-service: serving HTTP on port %d\n", svc->httpPort());
  svc->run();
  done = true;
  pthread_kill(signals.native_handle(), SIGTERM);  // wake sigwait if no signal came
  signals.join();
  svc.reset();
  std::fprintf(stderr, "drcmpc-service: stopped\n");
  return 0;
}
