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
//  - at most max_connections connections, and max_connections_per_peer from one peer address.
//    Over max_connections a new connection gets 503 and is closed. At the per-peer cap, with
//    replace_at_peer_cap, the peer's connection that has waited longest here without a
//    complete request (idle ones first) makes room for the new one: every local client is
//    127.0.0.1, so a cap that refused the newest connection let one local user holding idle
//    connections lock out all others; without it, the new connection gets 503;
//  - the request must be framed unambiguously: header names are tokens (no spaces: a proxy
//    and httplib would disagree on "Content-Length : 2"), HTTP/1.1 needs one Host, and Host,
//    Origin, Authorization and Content-Type may appear once (400 otherwise);
//  - an answered response is written by the gate, not by a request thread: whatever the socket
//    does not take at once waits here until the client reads it, at most send_timeout_ms (then
//    the connection is closed). The next request of a connection is read only once its
//    previous response is out, so a client that pipelines and never reads holds one response
//    and no thread. At most max_buffered_response_bytes wait in all; past that a request
//    thread writes its response itself, within send_timeout_ms.
//  - after stopAccepting(), a request that arrives within shutdown_grace_ms gets 503
//    shutting_down; then every waiting connection is closed.
// The gate answers those refusals itself, with the body the caller formats (the one error
// format), and closes the connection.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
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
  bool replace_at_peer_cap = true;
  int send_timeout_ms = 10000;
  std::size_t max_buffered_response_bytes = 64u << 20;
  int shutdown_grace_ms = 500;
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
  // The complete response to c's request (any thread): sent at once as far as the socket takes
  // it, the rest by the gate (see above); then c waits for its next request, or is closed when
  // close_after. Returns without waiting for the client, except past
  // max_buffered_response_bytes.
  void respond(ArrivedConnection c, std::string response, bool close_after);
  // Requests that arrive from now on get 503 shutting_down (for shutdown_grace_ms), responses
  // still go out; new connections too are answered 503.
  void stopAccepting();
  // stopAccepting(), then, once the responses waiting here are out (or past their deadline)
  // and the grace has passed, closes every connection and joins the thread.
  void stop();
  // A large buffer was freed (any thread): the gate's thread gives free heap memory back to
  // the system soon (at most every 100 ms), see trimIfDue.
  void noteLargeRelease();
  // Open connections, and those waiting for a client to read its response (for /metrics).
  int openConnections() const;
  int connectionsSending() const;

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
  // The framing problem of a request's headers, as a refusal, or false when they are sound.
  bool refuseBadFraming(Waiting& w, std::size_t header_end);
  // Sends what the socket takes of w's response; true when the connection stays in the gate.
  bool flush(Waiting& w);
  // w's response is out: it waits for its next request (or is closed).
  bool responded(Waiting& w);
  // w no longer holds a response (sent, or given up on).
  void doneSending(Waiting& w);
  void trimIfDue();
  // At the per-peer cap: closes the peer's longest-waiting connection without a complete
  // request, or refuses w when there is none.
  void makeRoomForPeer(std::vector<std::unique_ptr<Waiting>>& waiting, Waiting& w);

  const HttpLimits limits_;
  const Ready ready_;
  const ErrorResponse error_response_;
  int wake_pipe_[2] = {-1, -1};

  mutable std::mutex mutex_;
  bool stopping_ = false;   // stopAccepting() was called
  bool finishing_ = false;  // stop() was called
  std::chrono::steady_clock::time_point grace_end_;
  std::size_t buffered_bytes_ = 0;  // responses waiting for their clients to read them
  int sending_ = 0;
  std::uint64_t admitted_ = 0;  // admission order, for the per-peer policy
  std::atomic<bool> trim_due_{false};
  std::chrono::steady_clock::time_point last_trim_;  // the gate's thread only
  std::vector<std::unique_ptr<Waiting>> incoming_;   // handed over by admit/resume
  std::map<std::string, int> per_peer_;              // open connections by peer address
  int open_ = 0;
  std::thread thread_;
};

}  // namespace drcmpc::service
