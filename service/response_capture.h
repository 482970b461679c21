#pragma once
// A record of every HTTP response the service sends, one JSON line each (http.capture_file):
// {"method", "path", "status", "content_type", "body"} (the body when it is JSON, else only
// "body_bytes"). The service tests turn it on so that every response they receive is checked
// against service/openapi.json (tests/service/openapi_validate.cjs, docs/api.md). Off (no
// file) by default.
#include <cstddef>
#include <fstream>
#include <mutex>
#include <string>

namespace drcmpc::service {

class ResponseCapture {
 public:
  // path "": capture nothing. Appends to the file (a restarted service continues it).
  explicit ResponseCapture(const std::string& path);

  bool enabled() const { return enabled_; }
  // method and path as the request line had them ("" when no request line arrived).
  void record(const std::string& method, const std::string& path, int status,
              const std::string& content_type, const std::string& body);

 private:
  bool enabled_ = false;
  std::mutex mutex_;
  std::ofstream out_;
};

}  // namespace drcmpc::service
