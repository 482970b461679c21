// A corpus of bad requests against the real service: each gets the right 4xx with the one error
// format naming the field, changes nothing (no log line, no model change), and the service
// keeps answering. These are the HTTP level (syntax, framing, tokens, routes) and the other
// endpoints' bodies; the plan request's fields have their own corpus, sent over HTTP and DDS
// alike (bad_input_corpus.h, service_bad_input_test.cpp).
#include <gtest/gtest.h>

#include <functional>

#include "service_process.h"
#include "service_requests.h"

using nlohmann::json;
namespace t = drcmpc::test;

namespace {

const std::string kToken = "corpus-token-0123456789";

std::string request(const std::string& method, const std::string& path, const std::string& body,
                    const std::string& headers = "") {
  // POST bodies are JSON (any other Content-Type: 415, tests/service/service_hostile_test.cpp).
  return method + " " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n" + headers +
         (method == "POST" ? "Content-Type: application/json\r\n" : "") +
         (method == "GET" && body.empty()
              ? std::string()
              : "Content-Length: " + std::to_string(body.size()) + "\r\n") +
         "\r\n" + body;
}

std::string plan(const json& body) { return request("POST", "/v1/plan", body.dump()); }

struct BadCase {
  std::string name;
  std::string bytes;
  int status;
  std::string field;  // "" : not checked (httplib-level refusals)
};

std::string auth(const std::string& token) { return "Authorization: Bearer " + token + "\r\n"; }

// A training request with the tiny configuration changed.
std::string train(const std::function<void(json&)>& change) {
  json c = t::tinyTrainConfig();
  change(c);
  return request("POST", "/v1/train", json{{"config", c}}.dump(), auth(kToken));
}

std::vector<BadCase> corpus() {
  std::string deep = "{\"ego\":";
  for (int k = 0; k < 100; ++k) deep += "[";
  for (int k = 0; k < 100; ++k) deep += "]";
  deep += "}";
  const std::string predict_ok =
      R"("ego": {"px": 0, "py": 0.5, "theta": 0, "v": 10}, "obstacle": {"px": 10, "py": 0.5, "theta": 0, "v": 1})";
  return {
      // Syntax
      {"not JSON", request("POST", "/v1/plan", "plan please"), 400, "body"},
      {"empty body", request("POST", "/v1/plan", ""), 400, "body"},
      {"array body", request("POST", "/v1/plan", "[1, 2]"), 400, "body"},
      {"truncated JSON", request("POST", "/v1/plan", R"({"ego": {"px": 0)"), 400, "body"},
      {"1e999 overflows",
       request("POST", "/v1/plan", R"({"ego": {"px": 1e999, "py": 0.5, "theta": 0, "v": 1}})"), 400,
       "body"},
      {"nesting too deep", request("POST", "/v1/plan", deep), 400, "body"},
      // Size and framing
      {"body over 1 MiB", request("POST", "/v1/plan", std::string(2 << 20, ' ')), 413, "body"},
      {"chunked body",
       "POST /v1/plan HTTP/1.1\r\nHost: x\r\nConnection: close\r\nTransfer-Encoding: "
       "chunked\r\n\r\n5\r\n{\"a\":\r\n0\r\n\r\n",
       411, "Content-Length"},
      {"POST without a length", "POST /v1/plan HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n",
       411, "Content-Length"},
      {"garbage request line", "HELLO\r\n\r\n", 400, ""},
      {"unknown method", "BREW /v1/plan HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", 405,
       "method"},
      {"TRACE", "TRACE /v1/health HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", 405, "method"},
      // Tokens
      {"train without a token", request("POST", "/v1/train", R"({"config": {}})"), 401,
       "Authorization"},
      {"train with a wrong token",
       request("POST", "/v1/train", R"({"config": {}})", auth("wrong-token-0123456789")), 401,
       "Authorization"},
      {"activate with a wrong token",
       request("POST", "/v1/models/fixture/activate", R"({"version": 1})", auth("x")), 401,
       "Authorization"},
      {"activate with a basic token",
       request("POST", "/v1/models/fixture/activate", R"({"version": 1})",
               "Authorization: Basic " + kToken + "\r\n"),
       401, "Authorization"},
      // Routes and methods
      {"GET on a POST route", request("GET", "/v1/plan", ""), 405, "method"},
      {"DELETE a model", request("DELETE", "/v1/models/fixture", ""), 405, "method"},
      {"PUT training", request("PUT", "/v1/train", "{}"), 405, "method"},
      {"unknown route", request("GET", "/v1/plans", ""), 404, "path"},
      {"unknown job", request("GET", "/v1/jobs/job-42", ""), 404, "id"},
      {"unknown model file", request("GET", "/v1/models/nope", ""), 404, "name"},
      {"bad model name in the path", request("GET", "/v1/models/.hidden", ""), 400, "name"},
      // Other endpoints' bodies
      {"predict without positions", request("POST", "/v1/predict", "{" + predict_ok + "}"), 400,
       "positions"},
      {"predict with too few positions",
       request("POST", "/v1/predict", "{" + predict_ok + R"(, "positions": [[1, 0.5]]})"), 400,
       "positions"},
      {"predict with a bad position",
       request("POST", "/v1/predict", "{" + predict_ok + R"(, "positions": [[1, "a"]]})"), 400,
       "positions[0]"},
      {"predict with a class as number",
       request("POST", "/v1/predict",
               R"({"ego": {"px": 0, "py": 0.5, "theta": 0, "v": 10}, "obstacle": {"px": 10, )"
               R"("py": 0.5, "theta": 0, "v": 1, "class": 3}, "positions": [[1, 0.5]]})"),
       400, "obstacle.class"},
      {"train with config and records",
       request("POST", "/v1/train", R"({"config": {}, "records": []})", auth(kToken)), 400,
       "records"},
      {"train with an unknown option", train([](json& c) { c["bogus"] = 1; }), 400, "config.bogus"},
      {"train with a bad option value", train([](json& c) { c["fit"]["samples"] = 0; }), 400,
       "config.fit.samples"},
      {"train with a missing scenario", train([](json& c) { c["data"]["cases"] = {"nope.json"}; }),
       400, "config.data.cases[0].file"},
      {"train with records without an episode",
       request("POST", "/v1/train", R"({"records": [{"record": "step"}]})", auth(kToken)), 400,
       "records[0]"},
      {"train an invalid model name",
       request("POST", "/v1/train", R"({"model": "a/b", "config": {}})", auth(kToken)), 400,
       "model"},
      {"activate a version as string",
       request("POST", "/v1/models/fixture/activate", R"({"version": "1"})", auth(kToken)), 400,
       "version"},
      {"activate an unknown model",
       request("POST", "/v1/models/nope/activate", R"({"version": 1})", auth(kToken)), 404, "name"},
      {"log limit zero", request("GET", "/v1/log?limit=0", ""), 400, "limit"},
      {"log after negative", request("GET", "/v1/log?after=-1", ""), 400, "after"},
  };
}

}  // namespace

TEST(BadRequests, EachGetsTheRightStatusAndFieldAndChangesNothing) {
  t::ServiceOptions o;
  o.token = kToken;
  t::ServiceProcess svc(o);
  svc.start();
  const auto cases = corpus();
  ASSERT_GE(cases.size(), 30u);
  for (const BadCase& c : cases) {
    const t::RawReply r = t::rawHttp(svc.port(), c.bytes);
    EXPECT_EQ(r.status, c.status) << c.name << ": " << r.body;
    json body;
    ASSERT_NO_THROW(body = json::parse(r.body)) << c.name << ": " << r.body;
    ASSERT_TRUE(body.contains("error")) << c.name;
    EXPECT_TRUE(body["error"]["code"].is_string()) << c.name;
    EXPECT_FALSE(body["error"]["message"].get<std::string>().empty()) << c.name;
    if (!c.field.empty()) {
      EXPECT_EQ(body["error"]["field"], c.field) << c.name << ": " << r.body;
    }
    if (c.status == 401) {
      EXPECT_NE(r.headers.find("WWW-Authenticate: Bearer"), std::string::npos);
    }
    if (c.status == 405) {
      EXPECT_NE(r.headers.find("Allow: "), std::string::npos) << c.name;
    }
    // Still answering.
    const t::RawReply h =
        t::rawHttp(svc.port(), "GET /v1/health HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    ASSERT_EQ(h.status, 200) << "after " << c.name;
  }
  // Nothing changed: no plan logged, the model as it was, no job started.
  const json health = json::parse(
      t::rawHttp(svc.port(), "GET /v1/health HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
          .body);
  EXPECT_EQ(health["log_seq"], 0);
  EXPECT_EQ(health["default_model"]["version"], 1);
  EXPECT_TRUE(t::readLogLines(svc.logDir()).empty());
  // And a good request is answered and logged as the first line.
  const t::RawReply ok = t::rawHttp(svc.port(), plan(t::scenarioOneBody("nmpc", "good")));
  EXPECT_EQ(ok.status, 200) << ok.body;
  EXPECT_EQ(t::readLogLines(svc.logDir()).size(), 1u);
}
