// Eigen before httplib.h (httplib pulls <resolv.h>, whose _res macro breaks Eigen), for any
// translation unit that includes both.
#include <Eigen/Dense>
// clang-format off
#include <httplib.h>
// clang-format on

#include "clients/http_client.h"

namespace drcmpc::clients {

struct HttpClient::Impl {
  httplib::Client client;
  httplib::Headers headers;
  explicit Impl(const std::string& url) : client(url) {}
};

HttpClient::HttpClient(const std::string& base_url, std::string token)
    : impl_(std::make_unique<Impl>(base_url)) {
  impl_->client.set_keep_alive(true);
  impl_->client.set_tcp_nodelay(true);  // else each keep-alive request waits for delayed ACKs
  impl_->client.set_connection_timeout(5, 0);
  impl_->client.set_read_timeout(60, 0);
  impl_->client.set_write_timeout(60, 0);
  if (!token.empty()) impl_->headers.emplace("Authorization", "Bearer " + token);
}

HttpClient::~HttpClient() = default;

void HttpClient::setReadTimeout(std::chrono::milliseconds timeout) {
  impl_->client.set_read_timeout(timeout);
}

namespace {
HttpReply reply(const httplib::Result& r) {
  HttpReply out;
  if (!r) {
    out.error = httplib::to_string(r.error());
    return out;
  }
  out.status = r->status;
  out.body = r->body;
  return out;
}
}  // namespace

HttpReply HttpClient::get(const std::string& path) {
  return reply(impl_->client.Get(path.c_str(), impl_->headers));
}

HttpReply HttpClient::post(const std::string& path, const std::string& json_body) {
  return reply(impl_->client.Post(path.c_str(), impl_->headers, json_body, "application/json"));
}

}  // namespace drcmpc::clients
