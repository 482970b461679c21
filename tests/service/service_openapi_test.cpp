// service/openapi.json and the routes the server registers (service/api_routes.h, which the
// server checks its handlers against at start) are the same set, and the running server answers
// every documented route (no 404 "no route", no 405); the server serves the document, with its
// limits written from the validation's (service/openapi_document.h), and that is the checked-in
// file; requests generated from the document get declared statuses (openapi_requests.cjs); and
// /metrics passes promtool's lint. Every response of every service test is checked against the
// document by service.openapi_responses (openapi_validate.cjs, docs/api.md).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <thread>

#include "io/plan_json.h"
#include "service/api_routes.h"
#include "service_process.h"
#include "service_requests.h"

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

// The request fields the parser reads (io/plan_json.cpp writes each one it reads) are the ones
// PlanRequest and its parts document, both ways: a field the server plans with that the
// document lacks would be a request the document refuses and the server accepts.
TEST(OpenApi, PlanRequestDocumentsEveryFieldTheParserReads) {
  drcmpc::PlanRequest r;
  r.request_id = "every-field";
  r.planner = "drcmpc";
  r.ego << 0.0, 0.5, 0.0, 10.0;
  r.obstacles.push_back({"o", drcmpc::State(10.0, 0.5, 0.0, 1.0), "vehicle"});
  r.report_support = true;
  r.v_ref = 12.0;
  r.y_ref = 0.5;
  r.goal = Eigen::Vector2d(400.0, 0.5);
  r.epsilon = 0.1;
  r.alpha = 0.1;
  r.d_safe = 0.5;
  json written = drcmpc::toJson(r);
  written["model"] = "fixture";  // the service's own two fields
  written["client_id"] = "c-1";
  const json spec = json::parse(std::ifstream(DRCMPC_SOURCE_DIR "/service/openapi.json"));
  const json& schemas = spec["components"]["schemas"];
  auto sameKeys = [](const json& instance, const json& properties, const std::string& where) {
    std::set<std::string> a, b;
    for (auto it = instance.begin(); it != instance.end(); ++it) a.insert(it.key());
    for (auto it = properties.begin(); it != properties.end(); ++it) b.insert(it.key());
    EXPECT_EQ(a, b) << where;
  };
  sameKeys(written, schemas["PlanRequest"]["properties"], "PlanRequest");
  sameKeys(written["ego"], schemas["EgoState"]["properties"], "EgoState");
  sameKeys(written["u_prev"], schemas["Control"]["properties"], "Control");
  sameKeys(written["goal"], schemas["PlanRequest"]["properties"]["goal"]["properties"], "goal");
  sameKeys(written["obstacles"][0], schemas["ObstacleState"]["properties"], "ObstacleState");
  EXPECT_NO_THROW(drcmpc::planRequestFromJson(written));
}

// And the response side: every field the writer writes (a DRCMPC response with everything, the
// per-step support on the reachable support included) is a property of PlanResponse and its
// parts, which refuse any other (additionalProperties: false).
TEST(OpenApi, PlanResponseDocumentsEveryFieldTheWriterWrites) {
  drcmpc::PlanResponse r;
  r.request_id = "every-field";
  r.status = drcmpc::PlanStatus::SolvedSoft;
  r.field = "ego.v";
  r.planner = "drcmpc";
  r.model_name = "fixture";
  r.model_version = 1;
  r.fallback_cause = drcmpc::FallbackCause::Deadline;
  drcmpc::StepSupport s;
  s.samples = {Eigen::Vector2d(10.0, 0.5)};
  s.weights = {1.0};
  s.has_box = true;
  s.cells = {Eigen::Vector2d(11.0, 0.5)};
  r.obstacles = {{"o", "ckme", {Eigen::Vector2d(10.0, 0.5)}, {s}}};
  r.risk = {{-1.0}};
  r.epsilon = {0.1};
  r.epsilon_effective = {{0.1}};
  r.dr_support = "reachable";
  r.dr_support_margin = {{0.0}};
  r.saturation_radius = {{0.5}};
  r.distance_to_distributions = {{0.25}};
  r.dr_centre = "distribution";
  r.dr_kernel_length = 1.0;
  r.attempts = {{"cold", "ok", 3, 1.0, 2}};
  const json written = drcmpc::toJson(r);
  const json spec = json::parse(std::ifstream(DRCMPC_SOURCE_DIR "/service/openapi.json"));
  const json& res = spec["components"]["schemas"]["PlanResponse"]["properties"];
  auto documented = [](const json& instance, const json& properties, const std::string& where) {
    for (auto it = instance.begin(); it != instance.end(); ++it)
      EXPECT_TRUE(properties.contains(it.key())) << where << "." << it.key();
  };
  documented(written, res, "PlanResponse");
  const json& obstacle = res["obstacles"]["items"]["properties"];
  documented(written["obstacles"][0], obstacle, "obstacles[0]");
  documented(written["obstacles"][0]["support"][0], obstacle["support"]["items"]["properties"],
             "obstacles[0].support[0]");
  documented(written["attempts"][0], res["attempts"]["items"]["properties"], "attempts[0]");
}

TEST(OpenApi, TheServiceServesTheCheckedInDocumentWithTheProjectVersion) {
  t::ServiceProcess svc;
  svc.start();
  const auto r = t::rawHttp(
      svc.port(), "GET /v1/openapi.json HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_NE(r.headers.find("Content-Type: application/json"), std::string::npos) << r.headers;
  const json served = json::parse(r.body);
  EXPECT_EQ(served["info"]["version"], DRCMPC_VERSION);
  // The planner configuration the harness gives the service is config/planner.json, the
  // default: with it the served limits are the checked-in file's.
  const json file = json::parse(std::ifstream(DRCMPC_SOURCE_DIR "/service/openapi.json"));
  if (served != file) {
    const std::string out = DRCMPC_BINARY_DIR "/openapi.served.json";
    std::ofstream(out) << served.dump(2) << "\n";
    ADD_FAILURE() << "GET /v1/openapi.json differs from service/openapi.json (a limit of "
                     "kSchemaLimits, or the version, changed): the served document is in "
                  << out << "; copy it over service/openapi.json if the change is meant. Diff: "
                  << json::diff(file, served).dump().substr(0, 2000);
  }
  // The limits are the validation's: one spot check of each kind.
  const json& s = served["components"]["schemas"];
  EXPECT_EQ(s["PlanRequest"]["properties"]["obstacles"]["maxItems"], 16);
  EXPECT_EQ(s["PlanRequest"]["properties"]["request_id"]["maxLength"], 256);
  EXPECT_EQ(s["EgoState"]["properties"]["v"]["maximum"], 15.0);
  EXPECT_EQ(s["PredictRequest"]["properties"]["positions"]["minItems"], 7);
}

TEST(OpenApi, AnotherPlannerConfigurationServesItsOwnLimits) {
  char dir[] = "/tmp/drcmpc-openapi-config-XXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  json planner = json::parse(std::ifstream(DRCMPC_SOURCE_DIR "/config/planner.json"));
  planner["max_obstacles"] = 5;
  const std::string path = std::string(dir) + "/planner.json";
  std::ofstream(path) << planner.dump(2);
  t::ServiceOptions o;
  o.extra = {{"planner_config", path}};
  t::ServiceProcess svc(o);
  svc.start();
  const auto r = t::rawHttp(
      svc.port(), "GET /v1/openapi.json HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(
      json::parse(
          r.body)["components"]["schemas"]["PlanRequest"]["properties"]["obstacles"]["maxItems"],
      5);
  std::filesystem::remove_all(dir);
}

// Each documented example, and requests generated from the request schemas with one refused
// mutation each, against a running service (tests/service/openapi_requests.cjs).
TEST(OpenApi, GeneratedRequestsGetDeclaredStatusesAndRefusedOnesAreRefused) {
  t::ServiceProcess svc;
  svc.start();
  std::string out;
  const int code = t::runCommand(
      {"/usr/bin/env", "node", DRCMPC_SOURCE_DIR "/tests/service/openapi_requests.cjs", "--spec",
       DRCMPC_SOURCE_DIR "/service/openapi.json", "--url", svc.url(), "--count", "80", "--min",
       "200"},
      &out);
  std::cout << out;
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("0 requests accepted that the document refuses"), std::string::npos);
}

// promtool (Debian's prometheus package) lints /metrics: base units, _total counters, HELP and
// TYPE for every family. The requests the connection gate refuses are counted by status too.
TEST(Metrics, PromtoolFindsNothingToLintAndGateRefusalsAreCounted) {
  t::ServiceProcess svc;
  svc.start();
  auto post = [&svc](const json& plan) {
    const std::string body = plan.dump();
    return t::rawHttp(svc.port(),
                      "POST /v1/plan HTTP/1.1\r\nHost: x\r\nConnection: "
                      "close\r\nContent-Type: application/json\r\nContent-Length: " +
                          std::to_string(body.size()) + "\r\n\r\n" + body)
        .status;
  };
  EXPECT_EQ(post(t::scenarioOneBody("nmpc", "p")), 200);
  json unknown = t::scenarioOneBody("cmpc", "q");
  unknown["model"] = "nope";  // a refusal before planning: drcmpc_plan_refusals_total
  EXPECT_EQ(post(unknown), 404);
  EXPECT_EQ(t::rawHttp(svc.port(), "GET /v1/log HTTP/1.1\r\nHost: x\r\nX-Big: " +
                                       std::string(20000, 'a') + "\r\n\r\n")
                .status,
            431);
  EXPECT_EQ(t::rawHttp(svc.port(),
                       "POST /v1/plan HTTP/1.1\r\nHost: x\r\nContent-Type: "
                       "application/json\r\nContent-Length: 99999999\r\n\r\n")
                .status,
            413);
  const char* expected[] = {
      "drcmpc_http_requests_total{route=\"/v1/log\",method=\"GET\",status=\"431\"} 1",
      "drcmpc_http_requests_total{route=\"/v1/plan\",method=\"POST\",status=\"413\"} 1",
      "drcmpc_http_requests_total{route=\"/v1/plan\",method=\"POST\",status=\"200\"} 1",
      "drcmpc_plan_refusals_total{source=\"http\",code=\"unknown_model\"} 1",
      "# TYPE drcmpc_solve_seconds histogram"};
  auto hasAll = [&expected](const std::string& body) {
    for (const char* line : expected)
      if (body.find(line) == std::string::npos) return false;
    return true;
  };
  // httplib counts a request after it has written the answer: the client can be faster.
  t::RawReply m;
  for (int k = 0; k < 100; ++k) {
    m = t::rawHttp(svc.port(), "GET /metrics HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    if (m.status == 200 && hasAll(m.body)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(m.status, 200);
  for (const char* line : expected)
    EXPECT_NE(m.body.find(line), std::string::npos) << line << "\n" << m.body;
  EXPECT_EQ(m.body.find("drcmpc_solve_ms"), std::string::npos) << m.body;
  const std::string file = svc.dir() + "/metrics.txt";
  std::ofstream(file) << m.body;
  std::string out;
  const int code =
      t::runCommand({"/bin/sh", "-c", "promtool check metrics < '" + file + "' 2>&1"}, &out);
  EXPECT_EQ(code, 0) << out;
  EXPECT_EQ(out, "") << out;
}
