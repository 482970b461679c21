// DDS against the real service: participants in separate processes on loopback (the test process
// and drcmpc-client are clients; drcmpc-service is the server), on a domain of their own.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fstream>
#include <thread>

#include "clients/dds_plan_client.h"
#include "clients/http_client.h"
#include "idl/drcmpc.h"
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

drcmpc::PlanRequest scenarioOne(const std::string& planner) {
  return drcmpc::wireRequestFromJson(t::scenarioOneBody(planner, "")).request;
}

}  // namespace

TEST(Dds, RoundTripFromASeparateClientProcess) {
  auto svc = t::startWithDds();
  const std::string request = svc->dir() + "/request.json";
  std::ofstream(request) << t::scenarioOneBody("cmpc", "dds-round-trip").dump();
  std::string out;
  const int rc = t::runCommand({t::clientBinary(), "plan", "--dds", "--domain",
                                std::to_string(svc->domain()), "--profile", kProfile, request},
                               &out);
  ASSERT_EQ(rc, 0) << out << svc->stderrText();
  const json r = json::parse(out);
  EXPECT_EQ(r["request_id"], "dds-round-trip");
  EXPECT_TRUE(r["status"] == "solved" || r["status"] == "solved_soft" || r["status"] == "fallback");
  EXPECT_EQ(r["model"]["name"], "fixture");
  EXPECT_EQ(r["states"].size(), 9u);
  const auto lines = t::readLogLines(svc->logDir());
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]["source"], "dds");
  EXPECT_EQ(lines[0]["response"]["request_id"], "dds-round-trip");
  EXPECT_EQ(svc->stop(), 0);
}

TEST(Dds, EachClientGetsOnlyItsOwnResponsesThroughTheContentFilter) {
  auto svc = t::startWithDds();
  DdsPlanClient a(svc->domain(), kProfile, "client-a");
  DdsPlanClient b(svc->domain(), kProfile, "client-b");
  EXPECT_TRUE(a.filtered());
  EXPECT_TRUE(b.filtered());
  ASSERT_TRUE(a.waitForService(20s));
  ASSERT_TRUE(b.waitForService(20s));
  std::vector<std::string> errors;
  std::thread tb([&] {
    for (int k = 0; k < 20; ++k) {
      auto r = b.plan(scenarioOne("nmpc"), "", 30s);
      if (!r || r->client_id() != "client-b") errors.push_back("b " + std::to_string(k));
    }
  });
  for (int k = 0; k < 20; ++k) {
    auto r = a.plan(scenarioOne("nmpc"), "", 30s);
    ASSERT_TRUE(r.has_value()) << k;
    EXPECT_EQ(r->client_id(), "client-a");
    EXPECT_EQ(r->status(), "solved");
  }
  tb.join();
  EXPECT_TRUE(errors.empty()) << errors.front();
  EXPECT_EQ(t::readLogLines(svc->logDir()).size(), 40u);
}

TEST(Dds, BadRequestsAreAnsweredInvalidNamingTheField) {
  auto svc = t::startWithDds();
  DdsPlanClient c(svc->domain(), kProfile);
  ASSERT_TRUE(c.waitForService(20s));
  // DDS doubles can carry NaN, which JSON cannot.
  auto nan = scenarioOne("cmpc");
  nan.ego[0] = std::nan("");
  auto r = c.plan(nan, "", 30s);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->status(), "invalid");
  EXPECT_EQ(r->field(), "ego.px");
  r = c.plan(scenarioOne("cmpc"), "nope@3", 30s);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->status(), "invalid");
  EXPECT_EQ(r->field(), "model");
  r = c.plan(scenarioOne("teb"), "", 30s);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->field(), "planner");
  r = c.plan(scenarioOne("nmpc"), "", 30s);  // and still answering
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->status(), "solved");
  EXPECT_EQ(t::readLogLines(svc->logDir()).size(), 1u);  // only the plan
}

TEST(Dds, AClientIdOutsideTheRuleIsAnsweredInvalidNamingClientId) {
  auto svc = t::startWithDds();
  using namespace eprosima::fastdds::dds;
  // A raw participant: DdsPlanClient refuses such an id before sending, and a filtered reader
  // could not be made for it; this one reads every response.
  drcmpc::dds::Participant p(svc->domain(), kProfile);
  DataReader* responses = p.subscriber()->create_datareader(
      p.responseTopic(), drcmpc::dds::Participant::planReaderQos());
  DataWriter* requests =
      p.publisher()->create_datawriter(p.requestTopic(), drcmpc::dds::Participant::planWriterQos());
  ASSERT_NE(responses, nullptr);
  ASSERT_NE(requests, nullptr);
  PublicationMatchedStatus matched;
  for (int k = 0; k < 2000 && matched.current_count == 0; ++k) {
    requests->get_publication_matched_status(matched);
    if (matched.current_count == 0) std::this_thread::sleep_for(10ms);
  }
  ASSERT_GT(matched.current_count, 0);
  SubscriptionMatchedStatus heard;
  for (int k = 0; k < 2000 && heard.current_count == 0; ++k) {
    responses->get_subscription_matched_status(heard);
    if (heard.current_count == 0) std::this_thread::sleep_for(10ms);
  }
  ASSERT_GT(heard.current_count, 0);
  drcmpc::PlanRequest request = scenarioOne("nmpc");
  request.request_id = "bad-client-id";
  drcmpc::msg::PlanRequestMsg m = drcmpc::dds::toMsg(request, "car 7'", "");
  ASSERT_TRUE(requests->write(&m));
  drcmpc::msg::PlanResponseMsg r;
  SampleInfo info;
  bool got = false;
  for (int k = 0; k < 3000 && !got; ++k) {
    while (!got && responses->take_next_sample(&r, &info) ==
                       eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      got = info.valid_data && r.request_id() == "bad-client-id";
    if (!got) std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(got);
  EXPECT_EQ(r.status(), "invalid");
  EXPECT_EQ(r.field(), "client_id");
  EXPECT_TRUE(t::readLogLines(svc->logDir()).empty());  // refused before planning
}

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
  constexpr int kClients = 6;
  std::vector<std::unique_ptr<DdsPlanClient>> clients;
  for (int c = 0; c < kClients; ++c) {
    clients.push_back(std::make_unique<DdsPlanClient>(svc.domain(), kProfile));
    ASSERT_TRUE(clients.back()->waitForService(20s)) << c;
  }
  std::atomic<int> solved{0}, busy{0}, other{0}, ready{0};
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
        else
          ++solved;
      }
    });
  for (auto& th : threads) th.join();
  EXPECT_GT(busy, 0);
  EXPECT_GT(solved, 0);
  EXPECT_EQ(other, 0);
  EXPECT_EQ(t::readLogLines(svc.logDir()).size(), static_cast<std::size_t>(solved.load()));
}

// A hostile client's 100,000-character planner name is answered invalid without being echoed
// whole: the response carries it cut to 32 characters and "...".
TEST(Dds, ALongPlannerNameIsNotEchoedWhole) {
  auto svc = t::startWithDds();
  DdsPlanClient c(svc->domain(), kProfile);
  ASSERT_TRUE(c.waitForService(20s));
  auto r = c.plan(scenarioOne(std::string(100000, 'p')), "", 30s);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->status(), "invalid");
  EXPECT_EQ(r->field(), "planner");
  EXPECT_LE(r->planner().size(), 40u);
  EXPECT_LE(r->message().size(), 200u);
}
