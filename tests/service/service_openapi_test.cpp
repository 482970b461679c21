// service/openapi.json and the routes the server registers (service/api_routes.h, which the
// server checks its handlers against at start) are the same set, and the running server answers
// every documented route (no 404 "no route", no 405).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "service/api_routes.h"
#include "service_process.h"

using nlohmann::json;
namespace t = drcmpc::test;

namespace {

std::set<std::pair<std::string, std::string>> documented() {
  const json spec = json::parse(std::ifstream(DRCMPC_SOURCE_DIR "/service/openapi.json"));
  std::set<std::pair<std::string, std::string>> out;
  for (auto p = spec["paths"].begin(); p != spec["paths"].end(); ++p)
    for (auto m = p->begin(); m != p->end(); ++m) {
      std::string method = m.key();
      if (method == "parameters") continue;
      for (auto& c : method) c = static_cast<char>(std::toupper(c));
      out.insert({method, p.key()});
    }
  return out;
}

std::set<std::pair<std::string, std::string>> registered() {
  std::set<std::pair<std::string, std::string>> out;
  for (const auto& r : drcmpc::service::kApiRoutes) out.insert({r.method, r.path});
  return out;
}

}  // namespace

TEST(OpenApi, DocumentsExactlyTheRegisteredRoutes) {
  const auto doc = documented(), reg = registered();
  for (const auto& r : reg)
    EXPECT_TRUE(doc.count(r)) << "undocumented: " << r.first << " " << r.second;
  for (const auto& d : doc)
    EXPECT_TRUE(reg.count(d)) << "not served: " << d.first << " " << d.second;
  const json spec = json::parse(std::ifstream(DRCMPC_SOURCE_DIR "/service/openapi.json"));
  EXPECT_EQ(spec["openapi"].get<std::string>().substr(0, 2), "3.");
}

TEST(OpenApi, TheRunningServerAnswersEveryDocumentedRoute) {
  char dash[] = "/tmp/drcmpc-dashboard-XXXXXX";
  ASSERT_NE(mkdtemp(dash), nullptr);
  std::ofstream(std::string(dash) + "/index.html") << "<html></html>";
  t::ServiceOptions o;
  o.dashboard_dir = dash;
  t::ServiceProcess svc(o);
  svc.start();
  for (const auto& [method, path] : documented()) {
    std::string concrete = path;
    for (const auto& [param, value] :
         {std::pair<std::string, std::string>{"{name}", "fixture"}, {"{id}", "job-x"}})
      if (auto k = concrete.find(param); k != std::string::npos)
        concrete.replace(k, param.size(), value);
    const std::string body = method == "POST" ? "{}" : "";
    const auto r = t::rawHttp(
        svc.port(),
        method + " " + concrete + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n" +
            (method == "POST" ? "Content-Length: 2\r\nContent-Type: application/json\r\n" : "") +
            "\r\n" + body);
    EXPECT_NE(r.status, 0) << path;
    EXPECT_NE(r.status, 405) << path << ": " << r.body;
    if (r.status == 404) {
      EXPECT_EQ(r.body.find("\"code\":\"not_found\""), std::string::npos) << path;
    }
  }
  std::filesystem::remove_all(dash);
}
