#pragma once
// A hostile local client's tools, on raw loopback sockets: connections from a chosen 127.x
// source address (so that one process can play several peers), connections that never read,
// raw request bytes, and the service's own gauges and memory as the observable state a test
// waits on instead of sleeping. Used by tests/service/service_hostile_test.cpp and
// bench/hostile_bench.cpp.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

namespace drcmpc::test::hostile {

using Clock = std::chrono::steady_clock;

inline double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// How long a functional test waits for an answer before it calls the service hung. Only a hang
// fails it: the hostile connections in these tests hold for 60 s (their configured timeouts),
// so a service they locked out misses this, while a slow answer on a loaded machine (the suite
// runs beside the container and Slurm tests) does not. How fast the answers are is measured by
// bench/hostile_bench.cpp, which has the latency targets.
constexpr std::chrono::seconds kHangTimeout{20};

// Latencies a functional test sees on the way: printed when it ends (ctest -V, or
// --output-on-failure), never asserted.
class LatencyReport {
 public:
  explicit LatencyReport(std::string what) : what_(std::move(what)) {}
  LatencyReport(const LatencyReport&) = delete;
  LatencyReport& operator=(const LatencyReport&) = delete;
  void add(double ms) { ms_.push_back(ms); }
  ~LatencyReport() {
    if (ms_.empty()) return;
    std::vector<double> s = ms_;
    std::sort(s.begin(), s.end());
    std::printf(
        "[ latency  ] %s: %zu answers, median %.1f ms, max %.1f ms (reported, not asserted)\n",
        what_.c_str(), s.size(), s[s.size() / 2], s.back());
  }

 private:
  std::string what_;
  std::vector<double> ms_;
};

// A TCP connection to the service from a chosen loopback source address (127.0.0.0/8 is all
// loopback), so that a test can play several peers. receive_buffer > 0 shrinks the socket's
// receive buffer first (a slow reader's): the kernel then holds little of what the service
// sends.
inline int connectFrom(const std::string& source, int port, int receive_buffer = 0) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (receive_buffer > 0)
    ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof receive_buffer);
  sockaddr_in from{};
  from.sin_family = AF_INET;
  inet_pton(AF_INET, source.c_str(), &from.sin_addr);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&from), sizeof from) != 0) {
    ::close(fd);
    return -1;
  }
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<uint16_t>(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

inline bool sendAll(int fd, const std::string& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

// Everything the server sends until it closes or timeout passes; closed tells which.
inline std::string readUntilClosed(int fd, std::chrono::milliseconds timeout, bool* closed) {
  std::string in;
  *closed = false;
  const auto until = Clock::now() + timeout;
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
    if (left <= 0) return in;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left)) <= 0) return in;
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) {
      *closed = true;
      return in;
    }
    in.append(buf, static_cast<std::size_t>(n));
  }
}

// One whole response (headers and the body its Content-Length announces) from a keep-alive
// connection, or what arrived before the server closed or timeout passed.
inline std::string readResponse(int fd, std::chrono::milliseconds timeout) {
  std::string in;
  const auto until = Clock::now() + timeout;
  for (;;) {
    const std::size_t end = in.find("\r\n\r\n");
    if (end != std::string::npos) {
      std::size_t length = 0;
      std::string head = in.substr(0, end);
      for (auto& ch : head) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      if (const auto at = head.find("\r\ncontent-length:"); at != std::string::npos)
        length = std::stoul(head.substr(at + 17));
      if (in.size() >= end + 4 + length) return in;
    }
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
    pollfd p{fd, POLLIN, 0};
    if (left <= 0 || ::poll(&p, 1, static_cast<int>(left)) <= 0) return in;
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) return in;
    in.append(buf, static_cast<std::size_t>(n));
  }
}

// Sends request on a new connection from source and returns everything until the server closes
// (or timeout).
inline std::string exchange(const std::string& source, int port, const std::string& request,
                            std::chrono::milliseconds timeout = std::chrono::milliseconds(3000)) {
  const int fd = connectFrom(source, port);
  if (fd < 0) return "";
  sendAll(fd, request);
  bool closed = false;
  std::string answer = readUntilClosed(fd, timeout, &closed);
  ::close(fd);
  return answer;
}

// How many responses a byte stream holds.
inline int responseCount(const std::string& stream) {
  int n = 0;
  for (std::size_t at = stream.find("HTTP/1.1 "); at != std::string::npos;
       at = stream.find("HTTP/1.1 ", at + 1))
    ++n;
  return n;
}

// A thread joined when it goes out of scope (a failed ASSERT returns early), stop set first.
struct JoinedThread {
  std::atomic<bool>& stop;
  std::thread thread;
  ~JoinedThread() {
    stop = true;
    if (thread.joinable()) thread.join();
  }
};

inline int statusOf(const std::string& response) {
  if (response.rfind("HTTP/1.1 ", 0) != 0) return 0;
  return std::stoi(response.substr(9, 3));
}

inline long rssKb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

// A gauge of GET /metrics ("drcmpc_http_connections"), asked from source; -1 when it cannot be
// read within timeout.
inline double metric(const std::string& source, int port, const std::string& name,
                     std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
  const std::string text =
      exchange(source, port,
               "GET /metrics HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n", timeout);
  const std::string key = "\n" + name + " ";
  const auto at = text.find(key);
  if (at == std::string::npos) return -1;
  return std::stod(text.substr(at + key.size()));
}

// Polls until done() holds or timeout passes; whether it held.
inline bool waitFor(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto until = Clock::now() + timeout;
  for (;;) {
    if (done()) return true;
    if (Clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// Polls the gauge `name` of /metrics (asked from source, which is one more connection) until
// holds(value) or kHangTimeout; whether it held. The synchronisation of these tests: the gate's
// own count of what it holds, instead of a sleep that hopes it is enough.
inline bool waitForGauge(const std::string& source, int port, const std::string& name,
                         const std::function<bool(double)>& holds) {
  return waitFor([&] { return holds(metric(source, port, name)); }, kHangTimeout);
}

}  // namespace drcmpc::test::hostile
