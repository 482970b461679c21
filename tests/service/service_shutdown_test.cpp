// Graceful shutdown of the real service: SIGTERM or SIGINT stops accepting, answers every
// request already admitted, flushes the log and exits 0.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <fstream>
#include <sstream>
#include <thread>

#include "clients/http_client.h"
#include "service_oracle.h"
#include "service_process.h"
#include "service_requests.h"

using drcmpc::clients::HttpClient;
using nlohmann::json;
namespace t = drcmpc::test;

TEST(Shutdown, SigtermAnswersAdmittedRequestsFlushesTheLogAndExitsZero) {
  t::ServiceOptions o;
  o.workers = 1;
  // Slow solves by configuration, so that the state waited on below lasts: DRCMPC among 16
  // obstacles takes 0.3-1 s a solve here (against ~0.1 s for 4), and without a solve deadline
  // it is never cut short. The first request holds the one worker for that long while the
  // other three, sent at the same moment, wait in the queue.
  o.max_cpu_time = t::kNoSolveDeadline;
  t::ServiceProcess svc(o);
  svc.start();
  constexpr int kClients = 4;
  std::atomic<int> ok{0};
  std::vector<std::string> outcome(kClients);  // per client: status and transport error
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c)
    clients.emplace_back([&, c] {
      HttpClient http(svc.url());
      json body = t::scenarioOneBody("drcmpc", t::tag("in-flight-", c));
      body["report_support"] = true;  // so that the oracle sees the whole reachable support
      for (int o = 2; o <= 16; ++o)
        body["obstacles"].push_back({{"id", "obstacle-" + std::to_string(o)},
                                     {"px", 10.0 + 6.0 * (o - 1)},
                                     {"py", o % 2 == 0 ? 1.5 : 0.5},
                                     {"theta", 0.0},
                                     {"v", 1.0}});
      const auto r = http.post("/v1/plan", body.dump());
      outcome[c] = std::to_string(r.status) + " " + r.error + " " + r.body.substr(0, 200);
      if (r.status == 200) ++ok;
    });
  // Wait until the single worker is busy and every other request waits in its queue (admitted:
  // the signal must not catch a request still arriving). Polled, not slept: the state lasts a
  // whole solve, far longer than one poll.
  HttpClient probe(svc.url());
  bool queued = false;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!queued && std::chrono::steady_clock::now() < until) {
    const auto h = probe.get("/v1/health");
    queued = h.status == 200 && json::parse(h.body)["queue_depth"].get<int>() >= kClients - 1;
    if (!queued) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(queued);
  svc.signal(SIGTERM);
  for (auto& th : clients) th.join();
  EXPECT_EQ(svc.wait(), 0) << svc.stderrText();
  EXPECT_EQ(ok, kClients) << [&] {  // admitted before the signal: all answered
    std::string all;
    for (const auto& o : outcome) all += o + "\n";
    return all;
  }();
  // Flushed: one complete line per answer.
  const auto lines = t::readLogLines(svc.logDir());
  EXPECT_EQ(lines.size(), static_cast<std::size_t>(kClients));
  EXPECT_NE(svc.stderrText().find("stopped"), std::string::npos);
  // The answers given while stopping are whole plans: each solved one passes the oracle.
  t::ServiceOracle oracle(svc);
  for (const json& line : lines)
    oracle.expectAccepts(line["request"], line["response"], " answered during the shutdown");
  EXPECT_EQ(oracle.checked(), kClients) << "without a solve deadline every answer is a plan";
}

TEST(Shutdown, SigintExitsZeroToo) {
  t::ServiceProcess svc;
  svc.start();
  EXPECT_EQ(svc.stop(SIGINT), 0) << svc.stderrText();
}
