#pragma once
// drcmpc-service assembled: model store and served models, worker pool, response log, training
// jobs, and the two edges (HTTP always, DDS when enabled).
//
// Start-up fails with a clear message (configuration, store, log folder, port, DDS profile)
// before anything is served. Shutdown (requestStop, from the signal thread) is graceful: stop
// accepting on both edges, cancel a running training job (the store keeps its previous active
// version), answer every request already admitted, fsync the log, return from run().
#include <atomic>
#include <memory>

#include "service/service_config.h"

namespace drcmpc::service {

class Service {
 public:
  explicit Service(ServiceConfig config);
  ~Service();
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;

  int httpPort() const;
  // Serves until requestStop(), then shuts down as above.
  void run();
  // Callable from any thread, any number of times, also before run().
  void requestStop();
  bool stopRequested() const { return stop_requested_; }

 private:
  struct Parts;
  std::unique_ptr<Parts> parts_;
  std::atomic<bool> stop_requested_{false};
};

}  // namespace drcmpc::service
