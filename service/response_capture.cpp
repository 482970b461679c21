#include "service/response_capture.h"

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace drcmpc::service {

ResponseCapture::ResponseCapture(const std::string& path) : enabled_(!path.empty()) {
  if (!enabled_) return;
  out_.open(path, std::ios::app | std::ios::binary);
  if (!out_) throw std::runtime_error("http.capture_file: cannot open '" + path + "'");
}

void ResponseCapture::record(const std::string& method, const std::string& path, int status,
                             const std::string& content_type, const std::string& body) {
  if (!enabled_) return;
  using nlohmann::json;
  json line = {{"method", method},
               {"path", path},
               {"status", status},
               {"content_type", content_type},
               {"body_bytes", body.size()}};
  // Only JSON bodies are kept whole: the others (dashboard files, /metrics) are checked by
  // their content type, and the plotting library alone is megabytes.
  if (content_type.rfind("application/json", 0) == 0) line["body"] = body;
  const std::string text = line.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  out_ << text;
  out_.flush();  // a test may kill the service at any moment: each line is whole when written
}

}  // namespace drcmpc::service
