// Each HTTP endpoint of the real service process, answered as docs/service.md and
// service/openapi.json say.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "clients/http_client.h"
#include "io/model_json.h"
#include "io/plan_json.h"
#include "io/wire_json.h"
#include "service_oracle.h"
#include "service_process.h"
#include "service_requests.h"

using drcmpc::clients::HttpClient;
using drcmpc::clients::HttpReply;
using nlohmann::json;
namespace fs = std::filesystem;
namespace t = drcmpc::test;

namespace {

const std::string kToken = "test-token-0123456789";

// The service plans without a solve deadline (a loaded machine must not end a solve at the time
// limit), so that every plan of Scenario I must come back `solved`, and each one passes the
// independent oracle (service_oracle.h) with the fixture model and the service's configuration.
class Http : public ::testing::Test {
 protected:
  void SetUp() override {
    t::ServiceOptions o = t::withoutSolveDeadline();
    o.token = kToken;
    svc = std::make_unique<t::ServiceProcess>(o);
    // A dashboard folder with a file, a subfolder, a hidden file and a symlink leading out.
    dash = svc->dir() + "/dashboard";
    fs::create_directories(dash + "/sub");
    std::ofstream(dash + "/index.html") << "<html>drcmpc</html>";
    std::ofstream(dash + "/sub/app.js") << "console.log(1);";
    std::ofstream(dash + "/.secret") << "hidden";
    fs::create_symlink(svc->configPath(), dash + "/escape.json");
    json patch = {{"dashboard_dir", dash}};
    std::ofstream(svc->dir() + "/patch.json") << patch.dump();
    // Rewrite the configuration with the dashboard folder before starting.
    json config = json::parse(std::ifstream(svc->configPath()));
    config.merge_patch(patch);
    std::ofstream(svc->configPath()) << config.dump(2);
    svc->start();
    http = std::make_unique<HttpClient>(svc->url(), kToken);
    oracle = std::make_unique<t::ServiceOracle>(*svc);
  }

  json getJson(const std::string& path, int expect = 200) {
    const HttpReply r = http->get(path);
    EXPECT_EQ(r.status, expect) << path << ": " << r.body;
    return json::parse(r.body);
  }
  json postJson(const std::string& path, const json& body, int expect = 200) {
    const HttpReply r = http->post(path, body.dump());
    EXPECT_EQ(r.status, expect) << path << ": " << r.body;
    return json::parse(r.body);
  }
  // Plans body (a feasible situation) with the fixture model: the answer must be solved and pass
  // the oracle.
  json planSolved(const json& body) {
    const json r = postJson("/v1/plan", body);
    EXPECT_EQ(r["status"], "solved") << r.dump().substr(0, 400);
    oracle->expectAccepts(body, r, " over HTTP");
    return r;
  }
  // Starts a fixture training job and waits until it has finished; returns the job.
  json trainAndWait(const json& config = t::tinyTrainConfig()) {
    const json started = postJson("/v1/train", {{"model", "fixture"}, {"config", config}}, 202);
    const std::string id = started["job"]["id"];
    for (int k = 0; k < 6000; ++k) {
      const json j = getJson("/v1/jobs/" + id)["job"];
      if (j["state"] == "succeeded" || j["state"] == "failed") return j;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ADD_FAILURE() << "job " << id << " did not finish";
    return {};
  }

  std::unique_ptr<t::ServiceProcess> svc;
  std::unique_ptr<HttpClient> http;
  std::unique_ptr<t::ServiceOracle> oracle;
  std::string dash;
};

}  // namespace

TEST_F(Http, HealthReportsTheDefaultModelAndTheQueue) {
  const json h = getJson("/v1/health");
  EXPECT_EQ(h["status"], "ok");
  EXPECT_EQ(h["default_model"]["name"], "fixture");
  EXPECT_EQ(h["default_model"]["version"], 1);
  EXPECT_EQ(h["workers"], 2);
  EXPECT_EQ(h["queue_depth"], 0);
  EXPECT_EQ(h["queue_capacity"], 64);
}

TEST_F(Http, PlanAnswersEveryPlannerAndLogsEachPlanOnce) {
  for (const char* planner : {"nmpc", "cmpc", "drcmpc"}) {
    json body = t::scenarioOneBody(planner, std::string("id-") + planner);
    if (std::string(planner) == "drcmpc") body["report_support"] = true;  // the oracle's cells
    const json r = planSolved(body);
    EXPECT_EQ(r["request_id"], std::string("id-") + planner);
    EXPECT_EQ(r["planner"], planner);
    EXPECT_EQ(r["states"].size(), 9u);  // N + 1 with N = 8
    EXPECT_EQ(r["controls"].size(), 8u);
    // The solve ladder's log survives the worker's DDS message: at least one attempt, the last
    // one "ok", iterations summing to the response's.
    ASSERT_TRUE(r["attempts"].is_array());
    ASSERT_FALSE(r["attempts"].empty());
    EXPECT_EQ(r["attempts"].back()["status"], "ok");
    int iterations = 0;
    for (const json& a : r["attempts"]) iterations += a["iterations"].get<int>();
    EXPECT_EQ(iterations, r["iterations"].get<int>());
    if (std::string(planner) == "nmpc") {
      EXPECT_TRUE(r["model"].is_null());
    } else {
      EXPECT_EQ(r["model"]["name"], "fixture");
      EXPECT_EQ(r["model"]["version"], 1);
    }
  }
  const auto lines = t::readLogLines(svc->logDir());
  ASSERT_EQ(lines.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(lines[k]["record"], "plan");
    EXPECT_EQ(lines[k]["seq"], k + 1);
    EXPECT_EQ(lines[k]["source"], "http");
    EXPECT_EQ(lines[k]["model"]["name"], "fixture");
    // The simulator's step-record objects: the request as parsed, the response as answered.
    EXPECT_EQ(lines[k]["request"]["request_id"], lines[k]["response"]["request_id"]);
    EXPECT_TRUE(lines[k]["request"].contains("ego"));
    EXPECT_TRUE(lines[k]["response"].contains("states"));
  }
}

// report_support: the support of every DRCMPC row comes back through the planner process (the
// worker answers in CDR, idl/drcmpc.idl's flat StepSupport_ list), and the request's class and
// flag are what the log records.
TEST_F(Http, AReportSupportRequestGetsEachStepsSupportThroughThePlannerProcess) {
  json body = t::scenarioOneBody("drcmpc", "support-1");
  body["report_support"] = true;
  const json r = planSolved(body);
  ASSERT_EQ(r["status"], "solved") << r.dump();
  const json support = r["obstacles"][0].value("support", json::array());
  ASSERT_EQ(support.size(), 8u);  // a step's support per step, N = 8
  for (const json& s : support) {
    EXPECT_FALSE(s["samples"].empty());
    EXPECT_GE(s["weights"].size(), s["samples"].size());  // samples first, then any cells
  }
  for (const char* key : {"saturation_radius", "distance_to_distributions"})
    EXPECT_EQ(r[key].size(), 1u) << key;  // one row per obstacle
  EXPECT_TRUE(r["dr_centre"] == "distribution" || r["dr_centre"] == "embedding") << r.dump();
  // Without the flag, no support.
  body["report_support"] = false;
  body["request_id"] = "support-2";
  // Without the report the oracle knows only the samples' part of the support: it checks the
  // safety and that the bound bounds, not the bound's tightness (docs/testing.md).
  const json r2 = planSolved(body);
  EXPECT_EQ(r2["status"], "solved") << r2.dump().substr(0, 400);
  EXPECT_FALSE(r2["obstacles"][0].contains("support"));
  const auto lines = t::readLogLines(svc->logDir());
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0]["request"]["report_support"], true);
}

TEST_F(Http, PlanUsesTheNamedModelVersion) {
  ASSERT_EQ(trainAndWait()["version"], 2);
  json body = t::scenarioOneBody("cmpc", "pinned");
  body["model"] = "fixture@1";
  EXPECT_EQ(planSolved(body)["model"]["version"], 1);
  // Version 2 is the training job's: the oracle checks those plans with the file the service
  // serves for it.
  const drcmpc::CkmeModel v2 = drcmpc::modelFromJson(getJson("/v1/models/fixture?version=2"));
  const auto expectV2 = [&](const json& sent) {
    const json r = postJson("/v1/plan", sent);
    EXPECT_EQ(r["model"]["version"], 2);
    EXPECT_EQ(r["status"], "solved") << r.dump().substr(0, 400);
    drcmpc::oracle::expectOracleAccepts(&v2, drcmpc::wireRequestFromJson(sent).request,
                                        oracle->config(), drcmpc::planResponseFromJson(r),
                                        " with model version 2");
  };
  body["model"] = "fixture";
  expectV2(body);
  body.erase("model");
  expectV2(body);
}

TEST_F(Http, PredictGivesTheCkmeMeanAndTheConstantVelocityPoints) {
  json positions = json::array();
  for (int k = 1; k <= 7; ++k) positions.push_back({1.0 * k, 0.5});  // p(1..N-1)
  const json r =
      postJson("/v1/predict", {{"ego", {{"px", 0}, {"py", 0.5}, {"theta", 0}, {"v", 10}}},
                               {"obstacle", {{"px", 10}, {"py", 0.5}, {"theta", 0}, {"v", 1}}},
                               {"positions", positions}});
  EXPECT_EQ(r["model"]["name"], "fixture");
  ASSERT_EQ(r["predicted"].size(), 8u);
  ASSERT_EQ(r["constant_velocity"].size(), 8u);
  // Constant velocity: 10 m + i * 0.1 s * 1 m/s along x.
  EXPECT_NEAR(r["constant_velocity"][0][0].get<double>(), 10.1, 1e-12);
  EXPECT_NEAR(r["constant_velocity"][7][0].get<double>(), 10.8, 1e-12);
  for (const auto& p : r["predicted"]) EXPECT_TRUE(std::isfinite(p[0].get<double>()));
}

TEST_F(Http, ModelsListShowAndVersions) {
  const json list = getJson("/v1/models");
  EXPECT_EQ(list["default"], "fixture");
  ASSERT_EQ(list["models"].size(), 1u);
  EXPECT_EQ(list["models"][0]["name"], "fixture");
  EXPECT_EQ(list["models"][0]["active_version"], 1);
  // The full model file, datasets included.
  const json file = getJson("/v1/models/fixture");
  EXPECT_EQ(file["format"], "drcmpc-ckme/1");
  EXPECT_EQ(file["steps"].size(), 8u);
  EXPECT_TRUE(file["steps"][0].contains("Z"));
  const json versions = getJson("/v1/models/fixture/versions");
  EXPECT_EQ(versions["active_version"], 1);
  ASSERT_EQ(versions["versions"].size(), 1u);
  EXPECT_TRUE(versions["versions"][0]["active"].get<bool>());
  EXPECT_GT(versions["versions"][0]["size_bytes"].get<int>(), 1000);
  EXPECT_EQ(getJson("/v1/models/nope", 404)["error"]["code"], "unknown_model");
  EXPECT_EQ(getJson("/v1/models/nope/versions", 404)["error"]["field"], "name");
  // A model that exists without the version asked for: unknown_version, wherever it is named.
  EXPECT_EQ(getJson("/v1/models/fixture?version=99", 404)["error"]["code"], "unknown_version");
  json plan = t::scenarioOneBody("cmpc", "v99");
  plan["model"] = "fixture@99";
  const json refused = postJson("/v1/plan", plan, 404)["error"];
  EXPECT_EQ(refused["code"], "unknown_version");
  EXPECT_EQ(refused["field"], "model");
  plan["model"] = "nope@1";
  EXPECT_EQ(postJson("/v1/plan", plan, 404)["error"]["code"], "unknown_model");
}

TEST_F(Http, TrainingJobPublishesAndActivatesANewVersion) {
  const HttpReply started = http->post(
      "/v1/train", json{{"model", "fixture"}, {"config", t::tinyTrainConfig(11)}}.dump());
  ASSERT_EQ(started.status, 202) << started.body;
  const json job = json::parse(started.body)["job"];
  EXPECT_TRUE(job["state"] == "queued" || job["state"] == "running");
  EXPECT_EQ(job["model"], "fixture");
  const std::string id = job["id"];
  json done;
  for (int k = 0; k < 6000; ++k) {
    done = getJson("/v1/jobs/" + id)["job"];
    if (done["state"] == "succeeded" || done["state"] == "failed") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(done["state"], "succeeded") << done.dump();
  EXPECT_EQ(done["version"], 2);
  EXPECT_EQ(done["progress"], 1.0);
  EXPECT_EQ(getJson("/v1/models")["models"][0]["active_version"], 2);
  EXPECT_EQ(getJson("/v1/health")["default_model"]["version"], 2);
  EXPECT_EQ(getJson("/v1/jobs/job-none", 404)["error"]["code"], "unknown_job");
}

TEST_F(Http, ActivateSwitchesVersionsAndNeedsTheToken) {
  ASSERT_EQ(trainAndWait()["version"], 2);
  const json r = postJson("/v1/models/fixture/activate", {{"version", 1}});
  EXPECT_EQ(r["version"], 1);
  EXPECT_EQ(r["previous_version"], 2);
  EXPECT_EQ(getJson("/v1/models/fixture/versions")["active_version"], 1);
  EXPECT_EQ(planSolved(t::scenarioOneBody("cmpc", "after"))["model"]["version"], 1);

  HttpClient anonymous(svc->url());
  EXPECT_EQ(anonymous.post("/v1/models/fixture/activate", R"({"version": 2})").status, 401);
  HttpClient wrong(svc->url(), "not-the-token-at-all");
  EXPECT_EQ(wrong.post("/v1/models/fixture/activate", R"({"version": 2})").status, 401);
  EXPECT_EQ(wrong.post("/v1/train", json{{"config", t::tinyTrainConfig()}}.dump()).status, 401);
  EXPECT_EQ(getJson("/v1/models/fixture/versions")["active_version"], 1);  // unchanged
  EXPECT_EQ(postJson("/v1/models/fixture/activate", {{"version", 9}}, 404)["error"]["field"],
            "version");
}

TEST_F(Http, LogPagesByAfterAndLimit) {
  for (int k = 0; k < 5; ++k) planSolved(t::scenarioOneBody("nmpc", t::tag("log-", k), 0.1 * k));
  const json all = getJson("/v1/log");
  ASSERT_EQ(all["records"].size(), 5u);
  EXPECT_EQ(all["last_seq"], 5);
  EXPECT_EQ(all["next_after"], 5);
  const json page = getJson("/v1/log?after=2&limit=2");
  ASSERT_EQ(page["records"].size(), 2u);
  EXPECT_EQ(page["records"][0]["seq"], 3);
  EXPECT_EQ(page["records"][0]["request"]["request_id"], "log-2");
  EXPECT_EQ(page["next_after"], 4);
  EXPECT_TRUE(page["problems"].empty());
}

TEST_F(Http, MetricsSpeakPrometheusText) {
  planSolved(t::scenarioOneBody("nmpc", "m"));
  http->get("/v1/nothing");
  const HttpReply r = http->get("/metrics");
  ASSERT_EQ(r.status, 200);
  for (const char* line :
       {"drcmpc_http_requests_total{route=\"/v1/plan\",method=\"POST\",status=\"200\"} 1",
        "drcmpc_http_requests_total{route=\"unmatched\",method=\"GET\",status=\"404\"} 1",
        "drcmpc_plan_responses_total{source=\"http\",planner=\"nmpc\",status=\"",
        "drcmpc_solve_seconds_count{planner=\"nmpc\"} 1",
        "drcmpc_solve_seconds_bucket{planner=\"nmpc\",le=\"+Inf\"} 1",
        "drcmpc_solve_seconds_bucket{planner=\"nmpc\",le=\"2\"} 1", "drcmpc_queue_depth 0",
        "drcmpc_model_active_version{model=\"fixture\"} 1",
        "# TYPE drcmpc_solve_seconds histogram"})
    EXPECT_NE(r.body.find(line), std::string::npos) << line;
}

TEST_F(Http, StaticFilesStayInsideTheDashboardFolder) {
  HttpReply r = http->get("/");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.body, "<html>drcmpc</html>");
  r = http->get("/sub/app.js");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.body, "console.log(1);");
  const auto get = [&](const std::string& path) {
    return t::rawHttp(svc->port(),
                      "GET " + path + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  };
  EXPECT_NE(get("/sub/app.js").headers.find("text/javascript"), std::string::npos);
  for (const char* bad :
       {"/../service.json", "/sub/../../service.json", "/%2e%2e/service.json", "/escape.json",
        "/.secret", "/sub/%2e%2e/%2e%2e/fixture.json", "/missing.html", "/sub"})
    EXPECT_EQ(get(bad).status, 404) << bad;
}

TEST_F(Http, PythonExampleClientPlans) {
  std::string out;
  const int rc = t::runCommand(
      {"/usr/bin/python3", t::sourceDir() + "/clients/python/plan_example.py", "--url", svc->url()},
      &out);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("status"), std::string::npos) << out;
}
