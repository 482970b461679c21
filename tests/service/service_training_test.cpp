// Training jobs against the real service: a job bumps the model version while plans keep being
// answered (each on one whole model, never going back), and kill -9 in the middle of a job leaves
// the previous version active after a restart.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <fstream>
#include <thread>

#include "clients/http_client.h"
#include "service_process.h"
#include "service_requests.h"

using drcmpc::clients::HttpClient;
using nlohmann::json;
namespace t = drcmpc::test;

namespace {

json jobState(HttpClient& http, const std::string& id) {
  return json::parse(http.get("/v1/jobs/" + id).body)["job"];
}

}  // namespace

TEST(Training, AJobBumpsTheVersionWhilePlansContinue) {
  t::ServiceProcess svc;
  svc.start();
  std::atomic<bool> stop{false};
  std::atomic<int> errors{0}, answered{0}, went_back{0};
  std::atomic<int> newest{1};
  std::vector<std::thread> planners;
  for (int c = 0; c < 2; ++c)
    planners.emplace_back([&, c] {
      HttpClient http(svc.url());
      int seen = 1;
      for (int k = 0; !stop; ++k) {
        const auto r = http.post(
            "/v1/plan", t::scenarioOneBody("cmpc", t::tag("p", c) + t::tag("-", k)).dump());
        if (r.status != 200) {
          ++errors;
          continue;
        }
        ++answered;
        const int v = json::parse(r.body)["model"]["version"];
        if (v < seen) ++went_back;  // a later request on an older model: activation not atomic
        seen = std::max(seen, v);
        newest = std::max(newest.load(), v);
      }
    });
  HttpClient http(svc.url());
  // Training takes a few seconds, so plans are answered before, during and after it.
  const auto started =
      http.post("/v1/train", json{{"model", "fixture"}, {"config", t::tinyTrainConfig()}}.dump());
  ASSERT_EQ(started.status, 202) << started.body;
  const std::string id = json::parse(started.body)["job"]["id"];
  json job;
  bool saw_running = false;
  for (int k = 0; k < 3000; ++k) {
    job = jobState(http, id);
    saw_running |= job["state"] == "running";
    if (job["state"] == "succeeded" || job["state"] == "failed") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // Plans after success see the new version: keep planning until each client has seen it.
  for (int k = 0; k < 500 && newest < 2; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const int before_stop = answered;
  for (int k = 0; k < 500 && answered < before_stop + 4; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  stop = true;
  for (auto& th : planners) th.join();

  EXPECT_TRUE(saw_running);
  EXPECT_EQ(job["state"], "succeeded") << job.dump();
  EXPECT_EQ(job["version"], 2);
  EXPECT_EQ(errors, 0);
  EXPECT_EQ(went_back, 0);
  EXPECT_EQ(newest, 2);
  EXPECT_GT(answered, 4);
  // One log line per answered plan.
  EXPECT_EQ(t::readLogLines(svc.logDir()).size(), static_cast<std::size_t>(answered.load()));
  EXPECT_EQ(svc.stop(), 0);
}

TEST(Training, KillDashNineDuringAJobLeavesThePreviousModelActive) {
  t::ServiceProcess svc;
  svc.start();
  {
    HttpClient http(svc.url());
    // First a job that finishes: version 2 becomes the active one.
    auto r = http.post("/v1/train", json{{"config", t::tinyTrainConfig(5)}}.dump());
    ASSERT_EQ(r.status, 202);
    std::string id = json::parse(r.body)["job"]["id"];
    for (int k = 0; k < 3000 && jobState(http, id)["state"] != "succeeded"; ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_EQ(jobState(http, id)["version"], 2);
    // Then one that is killed while it runs.
    r = http.post("/v1/train", json{{"config", t::longTrainConfig()}}.dump());
    ASSERT_EQ(r.status, 202);
    id = json::parse(r.body)["job"]["id"];
    json job;
    for (int k = 0; k < 3000; ++k) {
      job = jobState(http, id);
      if (job["state"] == "running" && job["progress"].get<double>() > 0.0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_EQ(job["state"], "running");
  }
  svc.kill9();
  svc.start();
  HttpClient http(svc.url());
  const json versions = json::parse(http.get("/v1/models/fixture/versions").body);
  EXPECT_EQ(versions["active_version"], 2);
  EXPECT_EQ(versions["versions"].size(), 2u);  // nothing half-published
  const auto r = http.post("/v1/plan", t::scenarioOneBody("cmpc", "after-restart").dump());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(json::parse(r.body)["model"]["version"], 2);
  EXPECT_EQ(svc.stop(), 0);
}

TEST(Training, EpisodeLogRecordsRefitTheActiveModel) {
  t::ServiceProcess svc;
  svc.start();
  HttpClient http(svc.url());
  auto wait = [&](const std::string& id) {
    json job;
    for (int k = 0; k < 6000; ++k) {
      job = jobState(http, id);
      if (job["state"] == "succeeded" || job["state"] == "failed") break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return job;
  };
  // A trained version carries its training configuration, which an update refits with.
  auto r = http.post("/v1/train", json{{"config", t::tinyTrainConfig(4)}}.dump());
  ASSERT_EQ(r.status, 202) << r.body;
  ASSERT_EQ(wait(json::parse(r.body)["job"]["id"])["version"], 2);
  // New interaction: one simulated episode's log (header and step records).
  const std::string log = svc.dir() + "/episode.jsonl";
  std::string out;
  ASSERT_EQ(t::runCommand({t::cliBinary(), "simulate", "--scenario",
                           t::sourceDir() + "/config/scenarios/scenario1.json", "--planner", "nmpc",
                           "--behavior", "cooperative", "--steps", "15", "--out", log},
                          &out),
            0)
      << out;
  json records = json::array();
  std::ifstream in(log);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) records.push_back(json::parse(line));
  r = http.post("/v1/train", json{{"model", "fixture"}, {"records", records}}.dump());
  ASSERT_EQ(r.status, 202) << r.body;
  const json job = wait(json::parse(r.body)["job"]["id"]);
  EXPECT_EQ(job["kind"], "update");
  EXPECT_EQ(job["state"], "succeeded") << job.dump();
  EXPECT_EQ(job["version"], 3);
  EXPECT_EQ(json::parse(http.get("/v1/models/fixture/versions").body)["active_version"], 3);
}
