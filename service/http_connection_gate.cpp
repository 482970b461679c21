#include "service/http_connection_gate.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>

namespace drcmpc::service {
namespace {

using Clock = std::chrono::steady_clock;

std::string peerAddress(int fd) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  if (getpeername(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return "unknown";
  char text[INET6_ADDRSTRLEN] = {};
  if (addr.ss_family == AF_INET)
    inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(&addr)->sin_addr, text, sizeof text);
  else if (addr.ss_family == AF_INET6)
    inet_ntop(AF_INET6, &reinterpret_cast<sockaddr_in6*>(&addr)->sin6_addr, text, sizeof text);
  else
    return "unknown";
  return text;
}

bool equalsIgnoringCase(const std::string& a, const char* b) {
  std::size_t k = 0;
  for (; k < a.size() && b[k]; ++k)
    if (std::tolower(static_cast<unsigned char>(a[k])) !=
        std::tolower(static_cast<unsigned char>(b[k])))
      return false;
  return k == a.size() && !b[k];
}

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(" \t\r") - begin + 1);
}

// Where the headers end (one past the blank line), or npos while they have not.
std::size_t headerEnd(const std::string& buf) {
  const std::size_t crlf = buf.find("\n\r\n"), lf = buf.find("\n\n");
  if (crlf == std::string::npos && lf == std::string::npos) return std::string::npos;
  if (lf == std::string::npos || (crlf != std::string::npos && crlf < lf)) return crlf + 3;
  return lf + 2;
}

// A best-effort write of a small answer: the gate never waits for a client to read.
void sendAll(int fd, const std::string& bytes) {
  std::size_t sent = 0;
  for (int tries = 0; sent < bytes.size() && tries < 50; ++tries) {
    const ssize_t n =
        ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return;
    pollfd p{fd, POLLOUT, 0};
    if (::poll(&p, 1, 10) <= 0) return;
  }
}

}  // namespace

struct ConnectionGate::Waiting {
  ArrivedConnection c;
  std::string buffer;  // the request received so far
  Clock::time_point deadline;
  bool started = false;  // a byte of the next request has arrived (request_timeout_ms runs)
  // Refused: the answer is sent and the sending side shut; what the client still sends is read
  // and dropped for a moment, since closing a socket with unread bytes resets the connection
  // and the client could lose the answer.
  bool closing = false;
};

namespace {
constexpr auto kLinger = std::chrono::milliseconds(1000);
}  // namespace

ConnectionGate::ConnectionGate(HttpLimits limits, Ready ready, ErrorResponse error_response)
    : limits_(limits), ready_(std::move(ready)), error_response_(std::move(error_response)) {
  if (::pipe2(wake_pipe_, O_CLOEXEC | O_NONBLOCK) != 0)
    throw std::runtime_error("http: cannot create the connection gate's pipe");
  thread_ = std::thread([this] { loop(); });
}

ConnectionGate::~ConnectionGate() {
  stop();
  ::close(wake_pipe_[0]);
  ::close(wake_pipe_[1]);
}

void ConnectionGate::wake() {
  const char c = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_pipe_[1], &c, 1);
}

void ConnectionGate::admit(int fd) {
  const std::string peer = peerAddress(fd);
  std::unique_lock<std::mutex> lock(mutex_);
  if (stopping_) {
    lock.unlock();
    ::shutdown(fd, SHUT_RDWR);
    ::close(fd);
    return;
  }
  ++open_;
  const int from_peer = ++per_peer_[peer];
  if (open_ > limits_.max_connections || from_peer > limits_.max_connections_per_peer) {
    const bool peer_limit = from_peer > limits_.max_connections_per_peer;
    auto w = std::make_unique<Waiting>();
    w->c.fd = fd;
    w->c.peer = peer;
    refuse(*w, 503, "too_many_connections",
           peer_limit
               ? "connection: more than " + std::to_string(limits_.max_connections_per_peer) +
                     " open connections from " + peer + " (http.max_connections_per_peer)"
               : "connection: more than " + std::to_string(limits_.max_connections) +
                     " open connections (http.max_connections)",
           "connection");
    incoming_.push_back(std::move(w));
    lock.unlock();
    wake();
    return;
  }
  auto w = std::make_unique<Waiting>();
  w->c.fd = fd;
  w->c.peer = peer;
  incoming_.push_back(std::move(w));
  lock.unlock();
  wake();
}

void ConnectionGate::resume(ArrivedConnection c) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (stopping_) {
    lock.unlock();
    close(c);
    return;
  }
  auto w = std::make_unique<Waiting>();
  w->buffer = std::move(c.pending);
  c.pending.clear();
  c.request.clear();
  c.continue_sent = false;
  ++c.served;
  w->c = std::move(c);
  incoming_.push_back(std::move(w));
  lock.unlock();
  wake();
}

void ConnectionGate::close(const ArrivedConnection& c) { release(c.fd, c.peer); }

void ConnectionGate::release(int fd, const std::string& peer) {
  ::shutdown(fd, SHUT_RDWR);
  ::close(fd);
  std::lock_guard<std::mutex> lock(mutex_);
  --open_;
  if (auto it = per_peer_.find(peer); it != per_peer_.end() && --it->second <= 0)
    per_peer_.erase(it);
}

bool ConnectionGate::refuse(Waiting& w, int status, const std::string& code,
                            const std::string& message, const std::string& field) {
  // The request line, at most a header block's worth (431 may be for a request line alone).
  const std::string line = w.buffer.substr(
      0, std::min({w.buffer.find('\n'), w.buffer.size(), limits_.max_header_bytes}));
  sendAll(w.c.fd, error_response_(status, code, message, field, line));
  ::shutdown(w.c.fd, SHUT_WR);
  w.closing = true;
  w.deadline = Clock::now() + kLinger;
  return true;
}

void ConnectionGate::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_ && !thread_.joinable()) return;
    stopping_ = true;
  }
  wake();
  if (thread_.joinable()) thread_.join();
}

bool ConnectionGate::receive(Waiting& w) {
  char chunk[16384];
  // Never more than one request's worth: headers up to their limit plus the largest body.
  const std::size_t cap = limits_.max_header_bytes + limits_.body_limit_bytes + 1;
  for (;;) {
    const ssize_t n = ::recv(w.c.fd, chunk, sizeof chunk, MSG_DONTWAIT);
    if (n == 0) {
      release(w.c.fd, w.c.peer);  // the client closed
      return false;
    }
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) return true;
      release(w.c.fd, w.c.peer);
      return false;
    }
    w.buffer.append(chunk, static_cast<std::size_t>(n));
    if (w.closing) w.buffer.clear();
    if (w.buffer.size() > cap || static_cast<std::size_t>(n) < sizeof chunk) return true;
  }
}

bool ConnectionGate::examine(Waiting& w) {
  if (w.closing) return true;
  if (!w.started && !w.buffer.empty()) {
    w.started = true;
    w.deadline = Clock::now() + std::chrono::milliseconds(limits_.request_timeout_ms);
  }
  if (w.buffer.empty()) return true;
  const std::size_t end = headerEnd(w.buffer);
  if (end == std::string::npos || end > limits_.max_header_bytes) {
    if (w.buffer.size() <= limits_.max_header_bytes) return true;  // more headers to come
    return refuse(w, 431, "headers_too_large",
                  "headers: larger than the limit of " + std::to_string(limits_.max_header_bytes) +
                      " bytes (http.max_header_bytes)",
                  "headers");
    return false;
  }
  // The headers are complete: find the body's length before reading any of it.
  std::size_t length = 0;
  bool has_length = false, expect_continue = false;
  std::size_t line_start = w.buffer.find('\n') + 1;  // after the request line
  while (line_start < end) {
    const std::size_t line_end = w.buffer.find('\n', line_start);
    const std::string line = w.buffer.substr(line_start, line_end - line_start);
    line_start = line_end + 1;
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) continue;  // httplib answers the malformed line
    const std::string name = trim(line.substr(0, colon)), value = trim(line.substr(colon + 1));
    if (equalsIgnoringCase(name, "Expect"))
      expect_continue = equalsIgnoringCase(value, "100-continue");
    if (!equalsIgnoringCase(name, "Content-Length")) continue;
    if (value.empty() || value.size() > 18 ||
        value.find_first_not_of("0123456789") != std::string::npos) {
      return refuse(
          w, 400, "invalid_request",
          "Content-Length: must be a whole number of bytes, got '" + value.substr(0, 40) + "'",
          "Content-Length");
      return false;
    }
    const std::size_t v = std::stoull(value);
    if (has_length && v != length) {
      return refuse(w, 400, "invalid_request", "Content-Length: given twice with different values",
                    "Content-Length");
      return false;
    }
    has_length = true;
    length = v;
  }
  if (length > limits_.body_limit_bytes) {
    return refuse(
        w, 413, "payload_too_large",
        "body: larger than the limit of " + std::to_string(limits_.body_limit_bytes) + " bytes",
        "body");
    return false;
  }
  if (w.buffer.size() < end + length) {
    if (expect_continue && !w.c.continue_sent) {
      sendAll(w.c.fd, "HTTP/1.1 100 Continue\r\n\r\n");
      w.c.continue_sent = true;
    }
    return true;
  }
  w.c.request = w.buffer.substr(0, end + length);
  w.c.pending = w.buffer.substr(end + length);
  ready_(std::move(w.c));
  return false;
}

void ConnectionGate::loop() {
  std::vector<std::unique_ptr<Waiting>> waiting;
  std::vector<pollfd> fds;
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_) break;
      for (auto& w : incoming_) {
        if (w->closing) {
          waiting.push_back(std::move(w));
          continue;
        }
        w->started = false;
        w->deadline = Clock::now() + std::chrono::milliseconds(limits_.idle_timeout_ms);
        waiting.push_back(std::move(w));
      }
      incoming_.clear();
    }
    // A resumed connection may already hold its next request (pipelining).
    for (auto& w : waiting)
      if (!w->buffer.empty() && !w->started && !examine(*w)) w.reset();
    waiting.erase(std::remove(waiting.begin(), waiting.end(), nullptr), waiting.end());

    Clock::time_point next = Clock::now() + std::chrono::seconds(1);
    fds.assign(1, pollfd{wake_pipe_[0], POLLIN, 0});
    for (const auto& w : waiting) {
      fds.push_back(pollfd{w->c.fd, POLLIN, 0});
      next = std::min(next, w->deadline);
    }
    const auto wait_ms = std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now());
    ::poll(fds.data(), fds.size(), static_cast<int>(std::max<long long>(0, wait_ms.count() + 1)));
    if (fds[0].revents & POLLIN) {
      char drain[256];
      while (::read(wake_pipe_[0], drain, sizeof drain) > 0) {
      }
    }
    const Clock::time_point now = Clock::now();
    for (std::size_t k = 0; k < waiting.size(); ++k) {
      Waiting& w = *waiting[k];
      bool keep = true;
      if (fds[k + 1].revents & (POLLIN | POLLHUP | POLLERR)) keep = receive(w) && examine(w);
      if (keep && now >= w.deadline) {
        if (w.started && !w.closing) {
          refuse(w, 408, "request_timeout",
                 "request: did not arrive within " + std::to_string(limits_.request_timeout_ms) +
                     " ms (http.request_timeout_ms)",
                 "request");
        } else {
          release(w.c.fd, w.c.peer);  // idle (http.idle_timeout_ms), or done closing
          keep = false;
        }
      }
      if (!keep) waiting[k].reset();
    }
    waiting.erase(std::remove(waiting.begin(), waiting.end(), nullptr), waiting.end());
  }
  // Stopping: whatever waits here has no request to answer.
  std::vector<std::unique_ptr<Waiting>> rest;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    rest.swap(incoming_);
  }
  for (auto& w : rest) waiting.push_back(std::move(w));
  for (auto& w : waiting) release(w->c.fd, w->c.peer);
}

}  // namespace drcmpc::service
