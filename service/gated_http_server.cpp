// Eigen before httplib.h (see gated_http_server.h).
#include <Eigen/Dense>

#include "service/gated_http_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cctype>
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

// One request that has arrived whole: reads come from its bytes (then end of stream), writes
// are collected into the response, which the gate sends (ConnectionGate::respond): a client
// that does not read holds no request thread.
class ArrivedStream : public httplib::Stream {
 public:
  explicit ArrivedStream(const ArrivedConnection& c) : c_(c) {}

  bool is_readable() const override { return offset_ < c_.request.size(); }
  bool is_writable() const override { return true; }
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
    response_.append(ptr, size);
    return static_cast<ssize_t>(size);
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

  std::string& response() { return response_; }
  // The response's own headers say "Connection: close" (a refusal after which the rest of the
  // bytes cannot be trusted to be a next request).
  bool responseCloses() const {
    std::string head = response_.substr(0, response_.find("\r\n\r\n") + 2);
    std::transform(head.begin(), head.end(), head.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    return head.find("\r\nconnection: close\r\n") != std::string::npos;
  }

 private:
  const ArrivedConnection& c_;
  std::string response_;
  std::size_t offset_ = 0;
  bool continue_dropped_ = false;
};

// A request body at least this large (a rejected 1 MB body, say) leaves memory worth trimming.
constexpr std::size_t kLargeRequest = 64u << 10;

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
  ArrivedStream stream(c);
  // Not closed when draining: a request that arrives from now on gets 503 shutting_down from
  // the gate, which a client can tell from a dropped connection.
  const bool last = static_cast<std::size_t>(c.served + 1) >= keep_alive_max_count_;
  bool client_closes = false;
  const bool ok = process_request(stream, last, client_closes, nullptr);
  const bool close_after = !ok || last || client_closes || stream.responseCloses();
  if (c.request.size() >= kLargeRequest) gate_->noteLargeRelease();
  std::string response = std::move(stream.response());
  if (response.empty()) return gate_->close(c);
  gate_->respond(std::move(c), std::move(response), close_after);
}

void GatedServer::widenBacklog(int connections) { ::listen(svr_sock_, connections); }

void GatedServer::drain() {
  if (draining_.exchange(true)) return;
  gate_->stopAccepting();           // new requests: 503 shutting_down
  connection_threads_->shutdown();  // requests that arrived are answered
  gate_->stop();                    // their responses sent; every connection closed
}

int GatedServer::openConnections() const { return gate_->openConnections(); }
int GatedServer::connectionsSending() const { return gate_->connectionsSending(); }

}  // namespace drcmpc::service
