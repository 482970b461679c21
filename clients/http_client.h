#pragma once
// A small keep-alive HTTP client of drcmpc-service (cpp-httplib underneath, kept out of this
// header: httplib.h must come after Eigen, and only where it is used).
#include <chrono>
#include <memory>
#include <string>

namespace drcmpc::clients {

struct HttpReply {
  int status = 0;  // 0: no HTTP answer at all (connection refused, timeout)
  std::string body;
  std::string error;  // why, when status is 0
};

class HttpClient {
 public:
  // base_url: "http://127.0.0.1:8080". token: sent as "Authorization: Bearer" when not empty.
  explicit HttpClient(const std::string& base_url, std::string token = "");
  ~HttpClient();
  // How long to wait for an answer once connected (default 60 s).
  void setReadTimeout(std::chrono::milliseconds timeout);
  HttpReply get(const std::string& path);
  HttpReply post(const std::string& path, const std::string& json_body);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drcmpc::clients
