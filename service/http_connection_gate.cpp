#include "service/http_connection_gate.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <malloc.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>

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

// What the socket takes of bytes[from..] without waiting; false on an error (the client left).
bool sendNow(int fd, const std::string& bytes, std::size_t& sent) {
  while (sent < bytes.size()) {
    const ssize_t n =
        ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    return n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK);
  }
  return true;
}

// HTTP's token characters (RFC 9110 5.6.2): what a header name may consist of.
bool isTokenChar(unsigned char c) {
  return std::isalnum(c) || std::strchr("!#$%&'*+-.^_`|~", c) != nullptr;
}

// A response at least this large is worth giving its memory back for once it is freed.
constexpr std::size_t kLargeBuffer = 64u << 10;
constexpr auto kTrimInterval = std::chrono::milliseconds(100);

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
  // Sending a response: out[sent..] is still to go (deadline: http.send_timeout_ms); then the
  // connection is closed (close_after) or waits for its next request.
  bool sending = false;
  std::string out;
  std::size_t sent = 0;
  bool close_after = false;
  std::size_t counted = 0;  // the part of out counted in buffered_bytes_
  bool gone = false;        // closed to make room for a newer connection of its peer
  // Admitted past max_connections_per_peer: the gate's thread makes room for it.
  bool over_peer_cap = false;
  std::uint64_t order = 0;  // admission order: the longest-waiting connection goes first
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
  if (finishing_) {
    lock.unlock();
    ::shutdown(fd, SHUT_RDWR);
    ::close(fd);
    return;
  }
  ++open_;
  const int from_peer = ++per_peer_[peer];
  auto w = std::make_unique<Waiting>();
  w->c.fd = fd;
  w->c.peer = peer;
  w->order = ++admitted_;
  if (open_ > limits_.max_connections ||
      (from_peer > limits_.max_connections_per_peer && !limits_.replace_at_peer_cap)) {
    const bool peer_limit = open_ <= limits_.max_connections;
    refuse(*w, 503, "too_many_connections",
           peer_limit
               ? "connection: more than " + std::to_string(limits_.max_connections_per_peer) +
                     " open connections from " + peer + " (http.max_connections_per_peer)"
               : "connection: more than " + std::to_string(limits_.max_connections) +
                     " open connections (http.max_connections)",
           "connection");
  } else if (from_peer > limits_.max_connections_per_peer) {
    w->over_peer_cap = true;
  }
  incoming_.push_back(std::move(w));
  lock.unlock();
  wake();
}

void ConnectionGate::resume(ArrivedConnection c) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (finishing_) {
    lock.unlock();
    close(c);
    return;
  }
  auto w = std::make_unique<Waiting>();
  w->buffer = std::move(c.pending);
  // Freed, not cleared: an idle connection must not keep its last request's megabyte.
  std::string().swap(c.pending);
  std::string().swap(c.request);
  c.continue_sent = false;
  ++c.served;
  w->c = std::move(c);
  w->order = ++admitted_;
  incoming_.push_back(std::move(w));
  lock.unlock();
  wake();
}

void ConnectionGate::respond(ArrivedConnection c, std::string response, bool close_after) {
  std::size_t sent = 0;
  if (!sendNow(c.fd, response, sent)) return close(c);
  if (sent == response.size()) {
    if (response.size() >= kLargeBuffer) noteLargeRelease();
    return close_after ? close(c) : resume(std::move(c));
  }
  const std::size_t rest = response.size() - sent;
  const Clock::time_point deadline =
      Clock::now() + std::chrono::milliseconds(limits_.send_timeout_ms);
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (buffered_bytes_ + rest <= limits_.max_buffered_response_bytes) {
      buffered_bytes_ += rest;
      ++sending_;
      auto w = std::make_unique<Waiting>();
      w->c = std::move(c);
      w->out = std::move(response);
      w->sent = sent;
      w->sending = true;
      w->close_after = close_after;
      w->counted = rest;
      w->deadline = deadline;
      incoming_.push_back(std::move(w));
      lock.unlock();
      wake();
      return;
    }
  }
  // Past max_buffered_response_bytes: this thread writes the response itself, within the
  // deadline, so that slow readers cannot make the gate hold unbounded memory.
  for (;;) {
    if (!sendNow(c.fd, response, sent)) return close(c);
    if (sent == response.size()) break;
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    pollfd p{c.fd, POLLOUT, 0};
    if (left <= 0 || ::poll(&p, 1, static_cast<int>(left)) <= 0) return close(c);
  }
  noteLargeRelease();
  close_after ? close(c) : resume(std::move(c));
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

void ConnectionGate::stopAccepting() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return;
    stopping_ = true;
    grace_end_ = Clock::now() + std::chrono::milliseconds(limits_.shutdown_grace_ms);
  }
  wake();
}

void ConnectionGate::stop() {
  stopAccepting();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    finishing_ = true;
  }
  wake();
  if (thread_.joinable()) thread_.join();
}

int ConnectionGate::openConnections() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return open_;
}

int ConnectionGate::connectionsSending() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return sending_;
}

void ConnectionGate::noteLargeRelease() {
  trim_due_ = true;
  wake();
}

void ConnectionGate::trimIfDue() {
  if (!trim_due_ || Clock::now() - last_trim_ < kTrimInterval) return;
  trim_due_ = false;
  last_trim_ = Clock::now();
  // glibc keeps freed memory in its arenas (one per thread that allocated, up to 8 per core):
  // a burst of rejected 1 MB bodies left hundreds of megabytes resident for good. malloc_trim
  // gives back the free pages of every arena.
  ::malloc_trim(0);
}

bool ConnectionGate::flush(Waiting& w) {
  if (!sendNow(w.c.fd, w.out, w.sent)) {
    doneSending(w);
    release(w.c.fd, w.c.peer);
    return false;
  }
  if (w.sent < w.out.size()) return true;
  doneSending(w);
  return responded(w);
}

void ConnectionGate::doneSending(Waiting& w) {
  const std::size_t size = w.out.size();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    buffered_bytes_ -= w.counted;
    --sending_;
  }
  w.sending = false;
  std::string().swap(w.out);
  if (size >= kLargeBuffer) noteLargeRelease();
}

bool ConnectionGate::responded(Waiting& w) {
  bool finishing = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    finishing = finishing_;
  }
  if (w.close_after || finishing) {
    release(w.c.fd, w.c.peer);
    return false;
  }
  w.buffer = std::move(w.c.pending);
  std::string().swap(w.c.pending);
  std::string().swap(w.c.request);
  w.c.continue_sent = false;
  ++w.c.served;
  w.started = false;
  w.deadline = Clock::now() + std::chrono::milliseconds(limits_.idle_timeout_ms);
  if (w.buffer.empty()) return true;
  return examine(w);
}

void ConnectionGate::makeRoomForPeer(std::vector<std::unique_ptr<Waiting>>& waiting, Waiting& w) {
  w.over_peer_cap = false;
  Waiting* victim = nullptr;
  for (auto& other : waiting) {
    if (!other || other.get() == &w || other->c.peer != w.c.peer || other->sending ||
        other->closing || other->over_peer_cap)
      continue;
    // Idle connections go before ones with a request under way; older before newer.
    if (!victim || (victim->started && !other->started) ||
        (victim->started == other->started && other->order < victim->order))
      victim = other.get();
  }
  if (!victim) {
    refuse(w, 503, "too_many_connections",
           "connection: more than " + std::to_string(limits_.max_connections_per_peer) +
               " open connections from " + w.c.peer +
               " are being answered (http.max_connections_per_peer)",
           "connection");
    return;
  }
  if (victim->started) {
    refuse(*victim, 503, "too_many_connections",
           "connection: replaced by a newer connection from " + victim->c.peer +
               " (http.max_connections_per_peer)",
           "connection");
  } else {
    release(victim->c.fd, victim->c.peer);
    victim->gone = true;
  }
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
  // The headers are complete: their framing must be sound, and the body's length is known
  // before any of it is read.
  if (refuseBadFraming(w, end)) return true;
  std::size_t length = 0;
  bool has_length = false, expect_continue = false;
  std::size_t line_start = w.buffer.find('\n') + 1;  // after the request line
  while (line_start < end) {
    const std::size_t line_end = w.buffer.find('\n', line_start);
    const std::string line = w.buffer.substr(line_start, line_end - line_start);
    line_start = line_end + 1;
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) continue;  // refused by refuseBadFraming
    const std::string name = line.substr(0, colon), value = trim(line.substr(colon + 1));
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
  bool stopping = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping = stopping_;
  }
  if (stopping)
    return refuse(w, 503, "shutting_down", "the service is shutting down; retry elsewhere or later",
                  "");
  w.c.request = w.buffer.substr(0, end + length);
  w.c.pending = w.buffer.substr(end + length);
  std::string().swap(w.buffer);
  ready_(std::move(w.c));
  return false;
}

bool ConnectionGate::refuseBadFraming(Waiting& w, std::size_t header_end) {
  auto bad = [&](const std::string& message, const std::string& field) {
    refuse(w, 400, "invalid_request", message, field);
    return true;
  };
  const std::size_t first_end = w.buffer.find('\n');
  std::string request_line = w.buffer.substr(0, first_end);
  if (!request_line.empty() && request_line.back() == '\r') request_line.pop_back();
  const std::size_t last_space = request_line.rfind(' ');
  const std::string version =
      last_space == std::string::npos ? "" : request_line.substr(last_space + 1);
  int hosts = 0, origins = 0, authorizations = 0, content_types = 0;
  std::size_t line_start = first_end + 1;
  while (line_start < header_end) {
    const std::size_t line_end = w.buffer.find('\n', line_start);
    std::string line = w.buffer.substr(line_start, line_end - line_start);
    line_start = line_end + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;  // the blank line that ends the headers
    const std::size_t colon = line.find(':');
    const std::string name = line.substr(0, colon);
    if (colon == std::string::npos || name.empty() ||
        !std::all_of(name.begin(), name.end(),
                     [](char c) { return isTokenChar(static_cast<unsigned char>(c)); }))
      return bad("headers: '" + line.substr(0, 60) +
                     "' is not a header line (a name of token characters, no spaces, then ':')",
                 "headers");
    if (equalsIgnoringCase(name, "Host")) ++hosts;
    if (equalsIgnoringCase(name, "Origin")) ++origins;
    if (equalsIgnoringCase(name, "Content-Type")) ++content_types;
    if (equalsIgnoringCase(name, "Authorization")) {
      ++authorizations;
      std::string value = line.substr(colon + 1);
      value.erase(0, value.find_first_not_of(" \t"));
      // The token is compared exactly: whitespace after it would be trimmed away by httplib.
      if (!value.empty() && (value.back() == ' ' || value.back() == '\t'))
        return bad("Authorization: must end with the token, without trailing whitespace",
                   "Authorization");
    }
  }
  for (const auto& [count, name] : {std::pair<int, const char*>{hosts, "Host"},
                                    {origins, "Origin"},
                                    {authorizations, "Authorization"},
                                    {content_types, "Content-Type"}})
    if (count > 1) return bad(std::string(name) + ": given more than once", name);
  if (version == "HTTP/1.1" && hosts == 0)
    return bad("Host: an HTTP/1.1 request needs a Host header", "Host");
  return false;
}

void ConnectionGate::loop() {
  std::vector<std::unique_ptr<Waiting>> waiting;
  std::vector<pollfd> fds;
  auto drop_finished = [&waiting] {
    waiting.erase(std::remove_if(waiting.begin(), waiting.end(),
                                 [](const std::unique_ptr<Waiting>& w) { return !w || w->gone; }),
                  waiting.end());
  };
  for (;;) {
    bool stopping = false, finishing = false;
    Clock::time_point grace_end;
    std::vector<std::unique_ptr<Waiting>> arrived;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping = stopping_;
      finishing = finishing_;
      grace_end = grace_end_;
      arrived.swap(incoming_);
    }
    for (auto& w : arrived) {
      if (!w->closing && !w->sending) {
        w->started = false;
        w->deadline = Clock::now() + std::chrono::milliseconds(limits_.idle_timeout_ms);
      }
      Waiting& added = *w;
      waiting.push_back(std::move(w));
      if (added.over_peer_cap) makeRoomForPeer(waiting, added);
    }
    drop_finished();
    // A resumed connection may already hold its next request (pipelining).
    for (auto& w : waiting)
      if (!w->sending && !w->buffer.empty() && !w->started && !examine(*w)) w.reset();
    drop_finished();
    const Clock::time_point before_poll = Clock::now();
    if (stopping && before_poll >= grace_end) {
      // The grace is over: connections without a response under way are closed.
      for (auto& w : waiting)
        if (!w->sending && !w->closing) {
          release(w->c.fd, w->c.peer);
          w.reset();
        }
      drop_finished();
      if (finishing && waiting.empty()) break;
    }

    Clock::time_point next = before_poll + std::chrono::seconds(1);
    if (stopping) next = std::min(next, std::max(grace_end, before_poll + kTrimInterval));
    if (trim_due_) next = std::min(next, last_trim_ + kTrimInterval);
    fds.assign(1, pollfd{wake_pipe_[0], POLLIN, 0});
    for (const auto& w : waiting) {
      fds.push_back(pollfd{w->c.fd, static_cast<short>(w->sending ? POLLOUT : POLLIN), 0});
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
      if (w.gone) continue;
      bool keep = true;
      const short revents = fds[k + 1].revents;
      if (w.sending) {
        if (revents & (POLLOUT | POLLHUP | POLLERR)) keep = flush(w);
      } else if (revents & (POLLIN | POLLHUP | POLLERR)) {
        keep = receive(w) && examine(w);
      }
      if (keep && now >= w.deadline) {
        if (w.sending) {
          doneSending(w);  // the client did not read its response in time
          release(w.c.fd, w.c.peer);
          keep = false;
        } else if (w.started && !w.closing) {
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
    drop_finished();
    trimIfDue();
  }
  for (auto& w : waiting) {
    if (w->sending) doneSending(*w);
    release(w->c.fd, w->c.peer);
  }
}

}  // namespace drcmpc::service
