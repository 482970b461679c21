// Many clients at once: no errors, exactly one log line per response; and a full queue is
// refused at once with 503 + Retry-After instead of waiting.
#include <gtest/gtest.h>

#include <signal.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <thread>

#include "clients/http_client.h"
#include "service_oracle.h"
#include "service_process.h"
#include "service_requests.h"

using drcmpc::clients::HttpClient;
using nlohmann::json;
namespace t = drcmpc::test;

TEST(Concurrency, EightClientsTimesFiveHundredPlansOneLogLineEach) {
  constexpr int kClients = 8, kRequests = 500;
  t::ServiceOptions o;
  o.workers = 2;
  t::ServiceProcess svc(o);
  svc.start();
  std::atomic<int> ok{0};
  std::vector<std::vector<std::string>> failures(kClients);
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c)
    clients.emplace_back([&, c] {
      HttpClient http(svc.url());  // one keep-alive connection per client
      for (int k = 0; k < kRequests; ++k) {
        // Each client drives its own ego along the road, so its plans warm-start each other.
        json body = t::scenarioOneBody("nmpc", t::tag("c", c) + t::tag("-", k), 0.05 * k);
        body["client_id"] = t::tag("client-", c);
        const auto r = http.post("/v1/plan", body.dump());
        if (r.status == 200)
          ++ok;
        else if (failures[c].size() < 5)
          failures[c].push_back(std::to_string(r.status) + " " + r.body + r.error);
      }
    });
  for (auto& th : clients) th.join();
  for (int c = 0; c < kClients; ++c) EXPECT_TRUE(failures[c].empty()) << failures[c][0];
  ASSERT_EQ(ok, kClients * kRequests);

  const auto lines = t::readLogLines(svc.logDir());
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kClients * kRequests));
  std::set<std::string> ids;
  std::map<std::string, int> per_client;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    EXPECT_EQ(lines[k]["seq"], k + 1);  // one writer order, no gaps, no duplicates
    ids.insert(lines[k]["request"]["request_id"].get<std::string>());
    EXPECT_EQ(lines[k]["request"]["request_id"], lines[k]["response"]["request_id"]);
    ++per_client[lines[k]["client_id"].get<std::string>()];
  }
  EXPECT_EQ(ids.size(), lines.size());
  ASSERT_EQ(per_client.size(), static_cast<std::size_t>(kClients));
  for (const auto& [client, n] : per_client) EXPECT_EQ(n, kRequests) << client;
  // Every solved answer is a plan for its own request (eight clients' warm starts share two
  // planner processes), by the independent oracle. The solve deadline is on, so how many were
  // solved depends on the load; none may fail.
  t::ServiceOracle oracle(svc);
  for (std::size_t k = 0; k < lines.size(); ++k)
    oracle.expectAccepts(lines[k]["request"], lines[k]["response"],
                         " at log line " + std::to_string(k + 1));
  std::cout << oracle.checked() << " of " << lines.size() << " answers solved and checked\n";
  EXPECT_GT(oracle.checked(), 0);
  EXPECT_EQ(svc.stop(), 0);
}

TEST(Concurrency, AFullQueueIsRefusedAtOnceWith503) {
  t::ServiceOptions o;
  o.workers = 1;
  o.queue_capacity = 1;
  t::ServiceProcess svc(o);
  svc.start();
  // Twelve clients at once against one worker and one queue slot: at most two are admitted at
  // any moment, so some must be refused (DRCMPC solves take tens of milliseconds).
  constexpr int kClients = 12;
  std::atomic<int> ok{0}, busy{0}, other{0};
  std::atomic<bool> retry_after{true};
  std::atomic<int> ready{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c)
    clients.emplace_back([&, c] {
      HttpClient http(svc.url());
      http.get("/v1/health");  // connect first, then all send together
      ++ready;
      while (ready < kClients) std::this_thread::yield();
      for (int k = 0; k < 3; ++k) {
        const auto r = http.post(
            "/v1/plan", t::scenarioOneBody("drcmpc", t::tag("b", c) + t::tag("-", k)).dump());
        if (r.status == 200) {
          ++ok;
        } else if (r.status == 503) {
          ++busy;
          if (json::parse(r.body)["error"]["code"] != "busy") retry_after = false;
        } else {
          ++other;
        }
      }
    });
  for (auto& th : clients) th.join();
  EXPECT_GT(busy, 0);
  EXPECT_GT(ok, 0);
  EXPECT_EQ(other, 0);
  EXPECT_TRUE(retry_after);
  // The refused ones changed nothing: one log line per 200.
  EXPECT_EQ(t::readLogLines(svc.logDir()).size(), static_cast<std::size_t>(ok.load()));
  // And the Retry-After header is there.
  std::atomic<bool> seen{false};
  for (int attempt = 0; attempt < 20 && !seen; ++attempt) {
    std::vector<std::thread> burst;
    for (int c = 0; c < 6; ++c)
      burst.emplace_back([&] {
        const auto r =
            t::rawHttp(svc.port(),
                       "POST /v1/plan HTTP/1.1\r\nHost: x\r\nConnection: close\r\nContent-Type: "
                       "application/json\r\nContent-Length: " +
                           std::to_string(t::scenarioOneBody("drcmpc", "r").dump().size()) +
                           "\r\n\r\n" + t::scenarioOneBody("drcmpc", "r").dump());
        if (r.status == 503 && r.headers.find("Retry-After: 1") != std::string::npos) seen = true;
      });
    for (auto& th : burst) th.join();
  }
  EXPECT_TRUE(seen);
}

// The planner processes of a service: its children started with --planner-worker-fd.
std::vector<int> plannerProcesses(int service_pid) {
  std::vector<int> out;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string s;
    std::getline(stat, s);
    const auto close = s.rfind(')');
    int ppid = 0;
    char state = 0;
    if (close == std::string::npos ||
        std::sscanf(s.c_str() + close + 2, "%c %d", &state, &ppid) != 2 || ppid != service_pid)
      continue;
    std::ifstream cmd(e.path() / "cmdline");
    const std::string cmdline((std::istreambuf_iterator<char>(cmd)),
                              std::istreambuf_iterator<char>());
    if (cmdline.find("--planner-worker-fd") != std::string::npos) out.push_back(std::stoi(name));
  }
  return out;
}

TEST(Concurrency, AKilledPlannerProcessIsRestartedAndItsRequestGetsTheBrakingPlan) {
  t::ServiceOptions o;
  o.workers = 1;
  o.max_cpu_time = t::kNoSolveDeadline;  // the restarted worker's plan must be `solved`
  t::ServiceProcess svc(o);
  svc.start();
  HttpClient http(svc.url());
  ASSERT_EQ(http.post("/v1/plan", t::scenarioOneBody("nmpc", "before").dump()).status, 200);
  const auto workers = plannerProcesses(svc.pid());
  ASSERT_EQ(workers.size(), 1u);
  ::kill(workers[0], SIGKILL);
  // The one worker is dead: the next request finds out, gets the braking plan, and the worker
  // is started again for the one after.
  auto r = http.post("/v1/plan", t::scenarioOneBody("nmpc", "during").dump());
  ASSERT_EQ(r.status, 200) << r.body;
  json j = json::parse(r.body);
  EXPECT_EQ(j["status"], "fallback");
  EXPECT_NE(j["message"].get<std::string>().find("planner process failed"), std::string::npos);
  EXPECT_EQ(j["fallback_cause"], "worker_lost");
  EXPECT_EQ(j["attempts"].back()["kind"], "braking");
  EXPECT_LE(j["controls"][0][0].get<double>(), 0.0);  // braking
  const json after = t::scenarioOneBody("nmpc", "after");
  r = http.post("/v1/plan", after.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(json::parse(r.body)["status"], "solved");
  t::ServiceOracle(svc).expectAccepts(after, json::parse(r.body), " from the restarted worker");
  EXPECT_NE(http.get("/metrics").body.find("drcmpc_worker_restarts_total 1"), std::string::npos);
  const auto restarted = plannerProcesses(svc.pid());
  ASSERT_EQ(restarted.size(), 1u);
  EXPECT_NE(restarted[0], workers[0]);
  EXPECT_EQ(svc.stop(), 0);
}
