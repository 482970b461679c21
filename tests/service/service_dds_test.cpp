// DDS against the real service: participants in separate processes on loopback (the test process
// and drcmpc-client are clients; drcmpc-service is the server), on a domain of their own.
#include <gtest/gtest.h>

#include <atomic>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fstream>
#include <thread>

#include "clients/dds_plan_client.h"
#include "clients/http_client.h"
#include "idl/drcmpc.h"
#include "io/plan_json.h"
#include "service_oracle.h"
#include "service_process.h"
#include "service_requests.h"
#include "wire/dds_convert.h"
#include "wire/dds_participant.h"

using drcmpc::clients::DdsPlanClient;
using drcmpc::clients::HttpClient;
using nlohmann::json;
namespace t = drcmpc::test;
using namespace std::chrono_literals;

namespace {

const std::string kProfile = t::loopbackProfile();

// DRCMPC requests ask for the support report: the oracle needs the reachable cells to recompute
// the planner's worst case (docs/testing.md).
drcmpc::PlanRequest scenarioOne(const std::string& planner) {
  nlohmann::json body = t::scenarioOneBody(planner, "");
  if (planner == "drcmpc") body["report_support"] = true;
  return drcmpc::wireRequestFromJson(body).request;
}

}  // namespace

// The tests that require `solved` run the service without a solve deadline: a loaded machine
// must not end a solve at the time limit (ServiceOptions::max_cpu_time). Each solved answer
// passes the independent oracle (service_oracle.h).
TEST(Dds, RoundTripFromASeparateClientProcess) {
  auto svc = t::startWithDds(t::withoutSolveDeadline());
  t::ServiceOracle oracle(*svc);
  const std::string request = svc->dir() + "/request.json";
  const json body = t::scenarioOneBody("cmpc", "dds-round-trip");
  std::ofstream(request) << body.dump();
  std::string out;
  const int rc = t::runCommand({t::clientBinary(), "plan", "--dds", "--domain",
                                std::to_string(svc->domain()), "--profile", kProfile, request},
                               &out);
  ASSERT_EQ(rc, 0) << out << svc->stderrText();
  const json r = json::parse(out);
  EXPECT_EQ(r["request_id"], "dds-round-trip");
  EXPECT_EQ(r["status"], "solved") << out;
  oracle.expectAccepts(body, r, " through drcmpc-client over DDS");
  EXPECT_EQ(r["model"]["name"], "fixture");
  EXPECT_EQ(r["states"].size(), 9u);
  const auto lines = t::readLogLines(svc->logDir());
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]["source"], "dds");
  EXPECT_EQ(lines[0]["response"]["request_id"], "dds-round-trip");
  EXPECT_EQ(svc->stop(), 0);
}

TEST(Dds, EachClientGetsOnlyItsOwnResponsesThroughTheContentFilter) {
  auto svc = t::startWithDds(t::withoutSolveDeadline());
  t::ServiceOracle oracle(*svc);
  DdsPlanClient a(svc->domain(), kProfile, "client-a");
  DdsPlanClient b(svc->domain(), kProfile, "client-b");
  EXPECT_TRUE(a.filtered());
  EXPECT_TRUE(b.filtered());
  ASSERT_TRUE(a.waitForService(20s));
  ASSERT_TRUE(b.waitForService(20s));
  std::vector<std::string> errors;
  std::vector<drcmpc::msg::PlanResponseMsg> b_answers;
  std::thread tb([&] {
    for (int k = 0; k < 20; ++k) {
      auto r = b.plan(scenarioOne("nmpc"), "", 30s);
      if (!r || r->client_id() != "client-b") errors.push_back("b " + std::to_string(k));
      if (r) b_answers.push_back(*r);
    }
  });
  for (int k = 0; k < 20; ++k) {
    auto r = a.plan(scenarioOne("nmpc"), "", 30s);
    ASSERT_TRUE(r.has_value()) << k;
    EXPECT_EQ(r->client_id(), "client-a");
    EXPECT_EQ(r->status(), "solved");
    oracle.expectAccepts(scenarioOne("nmpc"), *r, " for client-a");
  }
  tb.join();
  // Client b's answers, checked here (the oracle's EXPECTs belong to the test's thread).
  for (const auto& r : b_answers) {
    EXPECT_EQ(r.status(), "solved");
    oracle.expectAccepts(scenarioOne("nmpc"), r, " for client-b");
  }
  EXPECT_TRUE(errors.empty()) << errors.front();
  EXPECT_EQ(t::readLogLines(svc->logDir()).size(), 40u);
}

// Bad requests over DDS (NaN, Inf, out of range, long strings, bad client ids, too many
// obstacles, the has_* flags) are the bad-input corpus's: bad_input_corpus.h,
// service_bad_input_test.cpp.

TEST(Dds, ActivationsArePublishedAsModelEvents) {
  auto svc = t::startWithDds();
  using namespace eprosima::fastdds::dds;
  drcmpc::dds::Participant p(svc->domain(), kProfile);
  DataReader* events =
      p.subscriber()->create_datareader(p.eventTopic(), drcmpc::dds::Participant::eventReaderQos());
  ASSERT_NE(events, nullptr);
  HttpClient http(svc->url());
  const auto started = http.post("/v1/train", json{{"config", t::tinyTrainConfig(9)}}.dump());
  ASSERT_EQ(started.status, 202);
  // Transient local: the event reaches this reader even if it matched after the activation.
  drcmpc::msg::ModelEventMsg e;
  SampleInfo info;
  bool got = false;
  for (int k = 0; k < 3000 && !got; ++k) {
    while (events->take_next_sample(&e, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      if (info.valid_data && e.version() == 2) got = true;
    if (!got) std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(got);
  EXPECT_EQ(e.event(), "activated");
  EXPECT_EQ(e.name(), "fixture");
  EXPECT_EQ(e.previous_version(), 1);
  EXPECT_EQ(e.time().back(), 'Z');
}

TEST(Dds, AFullQueueAnswersBusyAtOnce) {
  t::ServiceOptions o;
  o.dds = true;
  o.workers = 1;
  o.queue_capacity = 1;
  t::ServiceProcess svc(o);
  svc.start();
  t::ServiceOracle oracle(svc);
  constexpr int kClients = 6;
  std::vector<std::unique_ptr<DdsPlanClient>> clients;
  for (int c = 0; c < kClients; ++c) {
    clients.push_back(std::make_unique<DdsPlanClient>(svc.domain(), kProfile));
    ASSERT_TRUE(clients.back()->waitForService(20s)) << c;
  }
  std::atomic<int> solved{0}, busy{0}, other{0}, ready{0};
  // This service keeps the 0.5 s deadline (a slow queue is the point), so an answer may be a
  // fallback; those that are solved must pass the oracle. Collected per client, checked after.
  std::vector<std::vector<drcmpc::msg::PlanResponseMsg>> answers(kClients);
  std::vector<std::thread> threads;
  for (int c = 0; c < kClients; ++c)
    threads.emplace_back([&, c] {
      ++ready;
      while (ready < kClients) std::this_thread::yield();
      for (int k = 0; k < 2; ++k) {
        const auto r = clients[c]->plan(scenarioOne("drcmpc"), "", 60s);
        if (!r)
          ++other;
        else if (r->status() == "busy")
          ++busy;
        else if (r->status() == "invalid")
          ++other;
        else {
          ++solved;
          answers[c].push_back(*r);
        }
      }
    });
  for (auto& th : threads) th.join();
  for (const auto& client : answers)
    for (const auto& r : client)
      oracle.expectAccepts(scenarioOne("drcmpc"), r, " beside a full queue");
  EXPECT_GT(busy, 0);
  EXPECT_GT(solved, 0);
  EXPECT_EQ(other, 0);
  EXPECT_EQ(t::readLogLines(svc.logDir()).size(), static_cast<std::size_t>(solved.load()));
}
