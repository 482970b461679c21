// The DDS conversions of wire/dds_convert.h: a response survives toMsg and responseFromMsg field
// for field, the per-obstacle tables (risk, epsilon_effective, dr_support_margin) included.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "wire/dds_convert.h"

namespace drcmpc::dds {
namespace {

PlanResponse reachableResponse() {
  PlanResponse r;
  r.request_id = "convert-1";
  r.status = PlanStatus::Solved;
  r.planner = "drcmpc";
  r.model_name = "default";
  r.model_version = 3;
  r.controls = {Control(0.5, -0.1)};
  r.states = {State(0.0, 0.5, 0.0, 10.0), State(1.0, 0.5, 0.0, 10.05)};
  r.obstacles = {{"obstacle-1", "ckme", {Eigen::Vector2d(10.1, 0.5)}, {}},
                 {"obstacle-2", "ckme", {Eigen::Vector2d(20.1, 1.5)}, {}}};
  r.risk = {{-0.2}, {-std::numeric_limits<double>::infinity()}};
  r.epsilon = {0.1};
  r.epsilon_effective = {{0.1}, {0.1}};
  r.dr_support = "reachable";
  r.dr_support_margin = {{0.0}, {0.25}};
  r.iterations = 12;
  r.attempts = {{"warm", "ok", 12, 3.5}};
  return r;
}

TEST(WireConvert, AReachableResponseKeepsItsSupportAndMarginsOverDds) {
  const PlanResponse sent = reachableResponse();
  const msg::PlanResponseMsg m = toMsg(sent, "robot-7");
  EXPECT_EQ(m.client_id(), "robot-7");
  EXPECT_EQ(m.dr_support(), "reachable");
  ASSERT_EQ(m.dr_support_margin().size(), 2u);
  EXPECT_EQ(m.dr_support_margin()[1].values(), std::vector<double>{0.25});

  const auto got = responseFromMsg(m);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->dr_support, "reachable");
  EXPECT_EQ(got->dr_support_margin, sent.dr_support_margin);
  EXPECT_EQ(got->epsilon_effective, sent.epsilon_effective);
  ASSERT_EQ(got->risk.size(), 2u);
  EXPECT_EQ(got->risk[0], sent.risk[0]);
  EXPECT_TRUE(std::isinf(got->risk[1][0]) && got->risk[1][0] < 0);  // a vacuous bound stays -inf
  EXPECT_EQ(got->states.size(), 2u);
  EXPECT_EQ(got->attempts.size(), 1u);
}

TEST(WireConvert, AFallbackKeepsItsCauseOverDdsAndAnUnknownCauseIsRefused) {
  PlanResponse r = reachableResponse();
  r.status = PlanStatus::Fallback;
  r.fallback_cause = FallbackCause::Deadline;
  msg::PlanResponseMsg m = toMsg(r, "robot-7");
  EXPECT_EQ(m.fallback_cause(), "deadline");
  auto got = responseFromMsg(m);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->fallback_cause, FallbackCause::Deadline);
  EXPECT_EQ(responseFromMsg(toMsg(reachableResponse(), "robot-7"))->fallback_cause,
            FallbackCause::None);
  m.fallback_cause("tired");
  EXPECT_FALSE(responseFromMsg(m).has_value());
}

TEST(WireConvert, NonDrPlannersSendAnEmptySupport) {
  PlanResponse r = reachableResponse();
  r.planner = "nmpc";
  r.dr_support.clear();
  r.dr_support_margin.clear();
  const auto got = responseFromMsg(toMsg(r, "robot-7"));
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->dr_support, "");
  EXPECT_TRUE(got->dr_support_margin.empty());
}

}  // namespace
}  // namespace drcmpc::dds
