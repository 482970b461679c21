#pragma once
// The HTTP/JSON edge (cpp-httplib): the routes of api_routes.h, documented in openapi.json.
// httplib.h stays out of this header (it must be included after Eigen, and only here).
#include <memory>

#include "service/service_context.h"

namespace drcmpc::service {

class HttpApi {
 public:
  explicit HttpApi(ServiceContext& ctx);
  ~HttpApi();
  // Binds host:port (port 0: any free port) and returns the port. Throws when it cannot.
  int bind();
  // Serves until stop(); requests in flight are finished before it returns.
  void run();
  // Stops accepting connections (callable from any thread, also before run()).
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace drcmpc::service
