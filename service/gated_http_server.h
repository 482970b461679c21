#pragma once
// httplib's server with the connection gate (service/http_connection_gate.h) in front: httplib
// accepts connections and answers requests, but a connection reaches one of the `threads`
// connection threads only once its whole request has arrived. Include after Eigen (httplib.h
// pulls <resolv.h>, whose _res macro breaks Eigen).
// clang-format off
#include <httplib.h>
// clang-format on

#include <atomic>
#include <memory>

#include "service/http_connection_gate.h"

namespace drcmpc::service {

class GatedServer : public httplib::Server {
 public:
  // threads: connection threads answering complete requests.
  GatedServer(HttpLimits limits, int threads, ConnectionGate::ErrorResponse error_response);
  ~GatedServer() override;

  // After bind: room for this many connections waiting to be accepted. httplib listens with a
  // backlog of 5, so a burst of connections (100 hostile ones at once) left later ones, a
  // well-behaved client's among them, waiting seconds for the kernel to retry their SYN.
  void widenBacklog(int connections);

  // After listen_after_bind() returned: answers the requests that have arrived, closes every
  // other connection.
  void drain();

  // For /metrics: open connections, and those whose response waits for the client to read it.
  int openConnections() const;
  int connectionsSending() const;

 private:
  // httplib calls this, on its accept thread's task queue, for each accepted connection.
  bool process_and_close_socket(socket_t sock) override;
  void serve(ArrivedConnection c);

  std::atomic<bool> draining_{false};
  std::unique_ptr<httplib::ThreadPool> connection_threads_;
  std::unique_ptr<ConnectionGate> gate_;
};

}  // namespace drcmpc::service
