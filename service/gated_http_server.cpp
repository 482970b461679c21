// Eigen before httplib.h (see gated_http_server.h).
#include <Eigen/Dense>

#include "service/gated_http_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <cstring>

namespace drcmpc::service {
namespace {

void addressOf(const sockaddr_storage& addr, std::string& ip, int& port) {
  char text[INET6_ADDRSTRLEN] = {};
  if (addr.ss_family == AF_INET) {
    const auto* a = reinterpret_cast<const sockaddr_in*>(&addr);
    inet_ntop(AF_INET, &a->sin_addr, text, sizeof text);
    port = ntohs(a->sin_port);
  } else if (addr.ss_family == AF_INET6) {
    const auto* a = reinterpret_cast<const sockaddr_in6*>(&addr);
    inet_ntop(AF_INET6, &a->sin6_addr, text, sizeof text);
    port = ntohs(a->sin6_port);
  }
  ip = text;
}

// One request that has arrived whole: reads come from its bytes (then end of stream), writes go
// to the socket within the write timeout.
class ArrivedStream : public httplib::Stream {
 public:
  ArrivedStream(const ArrivedConnection& c, int write_timeout_ms)
      : c_(c), write_timeout_ms_(write_timeout_ms) {}

  bool is_readable() const override { return offset_ < c_.request.size(); }
  bool is_writable() const override {
    pollfd p{c_.fd, POLLOUT, 0};
    return ::poll(&p, 1, write_timeout_ms_) > 0 && (p.revents & POLLOUT);
  }
  ssize_t read(char* ptr, size_t size) override {
    const std::size_t n = std::min(size, c_.request.size() - offset_);
    std::memcpy(ptr, c_.request.data() + offset_, n);
    offset_ += n;
    return static_cast<ssize_t>(n);
  }
  ssize_t write(const char* ptr, size_t size) override {
    // The gate already answered "Expect: 100-continue"; httplib would answer it again.
    static constexpr char kContinue[] = "HTTP/1.1 100 ";
    if (c_.continue_sent && !continue_dropped_ && size >= sizeof kContinue - 1 &&
        std::memcmp(ptr, kContinue, sizeof kContinue - 1) == 0) {
      continue_dropped_ = true;
      return static_cast<ssize_t>(size);
    }
    if (!is_writable()) return -1;
    return ::send(c_.fd, ptr, size, MSG_NOSIGNAL);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    if (getpeername(c_.fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0)
      addressOf(addr, ip, port);
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    if (getsockname(c_.fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0)
      addressOf(addr, ip, port);
  }
  socket_t socket() const override { return c_.fd; }

 private:
  const ArrivedConnection& c_;
  int write_timeout_ms_;
  std::size_t offset_ = 0;
  bool continue_dropped_ = false;
};

}  // namespace

GatedServer::GatedServer(HttpLimits limits, int threads,
                         ConnectionGate::ErrorResponse error_response) {
  connection_threads_ = std::make_unique<httplib::ThreadPool>(static_cast<std::size_t>(threads));
  gate_ = std::make_unique<ConnectionGate>(
      limits,
      [this](ArrivedConnection c) {
        auto shared = std::make_shared<ArrivedConnection>(std::move(c));
        connection_threads_->enqueue([this, shared] { serve(std::move(*shared)); });
      },
      std::move(error_response));
  // httplib's own queue only hands accepted connections to the gate: one thread is plenty.
  new_task_queue = [] { return new httplib::ThreadPool(1); };
}

GatedServer::~GatedServer() { drain(); }

bool GatedServer::process_and_close_socket(socket_t sock) {
  gate_->admit(sock);
  return true;
}

void GatedServer::serve(ArrivedConnection c) {
  ArrivedStream stream(c, static_cast<int>(write_timeout_sec_ * 1000 + write_timeout_usec_ / 1000));
  const bool last = draining_ || static_cast<std::size_t>(c.served + 1) >= keep_alive_max_count_;
  bool client_closes = false;
  const bool ok = process_request(stream, last, client_closes, nullptr);
  if (!ok || last || client_closes)
    gate_->close(c);
  else
    gate_->resume(std::move(c));
}

void GatedServer::widenBacklog(int connections) { ::listen(svr_sock_, connections); }

void GatedServer::drain() {
  if (draining_.exchange(true)) return;
  gate_->stop();                    // no new requests; waiting connections closed
  connection_threads_->shutdown();  // requests that arrived are answered
}

}  // namespace drcmpc::service
