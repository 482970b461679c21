#pragma once
// The door of the HTTP edge: every accepted connection waits here, on one thread that polls
// them all, until a whole request (headers and the body its Content-Length announces) has
// arrived; only then does a connection thread get it. A client that sends a byte every few
// seconds, or nothing at all, so holds a file descriptor, never a thread, and never delays a
// well-behaved client (tests/service/service_hostile_test.cpp).
//
// Limits (HttpLimits, docs/service.md "Limits"):
//  - a request must arrive, headers and body, within request_timeout_ms of its first byte
//    (else 408 and the connection is closed);
//  - a connection without a request in progress is closed after idle_timeout_ms;
//  - headers larger than max_header_bytes get 431; a Content-Length that is not a whole number
//    gets 400 and one over body_limit_bytes gets 413, both at once, before any body is read;
//  - at most max_connections connections, and max_connections_per_peer from one peer address
//    (an over-limit connection gets 503 and is closed).
// The gate answers those refusals itself, with the body the caller formats (the one error
// format), and closes the connection.
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace drcmpc::service {

struct HttpLimits {
  int request_timeout_ms = 5000;
  int idle_timeout_ms = 5000;
  int max_connections = 512;
  int max_connections_per_peer = 32;
  std::size_t max_header_bytes = 16384;
  std::size_t body_limit_bytes = 1 << 20;
};

// A connection whose next request has arrived completely.
struct ArrivedConnection {
  int fd = -1;
  std::string peer;            // the peer's address, for the per-peer count
  std::string request;         // exactly one request: headers and body
  std::string pending;         // bytes already received after it (a pipelined next request)
  bool continue_sent = false;  // the gate answered "Expect: 100-continue" itself
  int served = 0;              // requests answered on this connection before this one
};

class ConnectionGate {
 public:
  // A refusal's complete HTTP response (status line, headers, body). request_line is the
  // refused request's first line as far as it arrived ("" when nothing did), so that the
  // refusal can be counted and recorded by route.
  using ErrorResponse =
      std::function<std::string(int status, const std::string& code, const std::string& message,
                                const std::string& field, const std::string& request_line)>;
  // Called on the gate's thread with each complete request; must not block.
  using Ready = std::function<void(ArrivedConnection)>;

  ConnectionGate(HttpLimits limits, Ready ready, ErrorResponse error_response);
  ~ConnectionGate();
  ConnectionGate(const ConnectionGate&) = delete;
  ConnectionGate& operator=(const ConnectionGate&) = delete;

  // A newly accepted connection (any thread). The gate owns fd from here on.
  void admit(int fd);
  // A connection whose request was answered and that stays open: wait for its next request.
  void resume(ArrivedConnection c);
  // A connection whose request was answered and that ends here.
  void close(const ArrivedConnection& c);
  // Closes every connection waiting here; resume() closes from now on. Joins the thread.
  void stop();

  const HttpLimits& limits() const { return limits_; }

 private:
  struct Waiting;
  void loop();
  void wake();
  void release(int fd, const std::string& peer);
  // Answers with an error and lets the connection linger closing; true (it stays, closing).
  bool refuse(Waiting& w, int status, const std::string& code, const std::string& message,
              const std::string& field);
  // Reads what fd has; true when the connection stays in the gate.
  bool receive(Waiting& w);
  // Acts on what w has received; true when the connection stays in the gate.
  bool examine(Waiting& w);

  const HttpLimits limits_;
  const Ready ready_;
  const ErrorResponse error_response_;
  int wake_pipe_[2] = {-1, -1};

  std::mutex mutex_;
  bool stopping_ = false;
  std::vector<std::unique_ptr<Waiting>> incoming_;  // handed over by admit/resume
  std::map<std::string, int> per_peer_;             // open connections by peer address
  int open_ = 0;
  std::thread thread_;
};

}  // namespace drcmpc::service
