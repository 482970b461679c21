// The DDS conversions of wire/dds_convert.h: a response survives toMsg and responseFromMsg field
// for field, the per-obstacle tables (risk, epsilon_effective, dr_support_margin) included.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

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

// A message through CDR bytes and back, as it travels between DDS participants and between the
// service and its planner processes (service/worker_protocol.cpp).
template <class T>
T throughCdr(const T& m) {
  eprosima::fastcdr::FastBuffer out;
  eprosima::fastcdr::Cdr writer(out);
  m.serialize(writer);
  std::string bytes(out.getBuffer(), writer.getSerializedDataLength());
  eprosima::fastcdr::FastBuffer in(bytes.data(), bytes.size());
  eprosima::fastcdr::Cdr reader(in);
  T back;
  back.deserialize(reader);
  return back;
}

TEST(WireConvert, AClassAndReportSupportSurviveTheRequest) {
  PlanRequest r;
  r.request_id = "support-1";
  r.planner = "drcmpc";
  r.obstacles = {{"lead", State(10, 0.5, 0, 1), "pedestrian"}, {"other", State(20, 0.5, 0, 1), ""}};
  r.report_support = true;
  const WireRequest got = fromMsg(throughCdr(toMsg(r, "robot-7", "")));
  EXPECT_TRUE(got.request.report_support);
  ASSERT_EQ(got.request.obstacles.size(), 2u);
  EXPECT_EQ(got.request.obstacles[0].obstacle_class, "pedestrian");
  EXPECT_EQ(got.request.obstacles[1].obstacle_class, "");
  r.report_support = false;
  EXPECT_FALSE(fromMsg(throughCdr(toMsg(r, "robot-7", ""))).request.report_support);
}

// Two obstacles, the first with the samples' support at two steps and the second with the
// reachable one at one step.
PlanResponse supportResponse() {
  PlanResponse r = reachableResponse();
  StepSupport a;
  a.samples = {Eigen::Vector2d(10.0, 0.4), Eigen::Vector2d(10.3, 0.6)};
  a.weights = {0.25, 0.75};
  StepSupport b = a;
  b.weights = {1.0 / 3.0, 2.0 / 3.0};
  StepSupport c;
  c.samples = {Eigen::Vector2d(20.0, 1.5)};
  c.weights = {0.5, 0.25, 0.25};
  c.has_box = true;
  c.box_lo = Eigen::Vector2d(19.0, 0.5);
  c.box_hi = Eigen::Vector2d(21.5, 2.5);
  c.cells = {Eigen::Vector2d(19.5, 1.0), Eigen::Vector2d(21.0, 2.0)};
  r.obstacles[0].support = {a, b};
  r.obstacles[1].support = {c};
  r.saturation_radius = {{0.75}, {std::numeric_limits<double>::infinity()}};
  r.distance_to_distributions = {{0.125}, {0.5}};
  r.dr_centre = "distribution";
  r.dr_kernel_length = 1.25;
  r.attempts = {{"cold", "ok", 12, 3.5, 7}};
  return r;
}

TEST(WireConvert, TheSupportTheDialAndEvaluationErrorsSurviveTheResponse) {
  const PlanResponse sent = supportResponse();
  const msg::PlanResponseMsg m = toMsg(sent, "robot-7");
  ASSERT_EQ(m.support().size(), 3u);  // flat: obstacle 0 steps 0, 1; obstacle 1 step 0
  EXPECT_EQ(m.support()[2].obstacle(), 1);
  EXPECT_EQ(m.support()[2].step(), 0);
  const auto got = responseFromMsg(throughCdr(m));
  ASSERT_TRUE(got.has_value());
  ASSERT_EQ(got->obstacles.size(), 2u);
  for (size_t o = 0; o < 2; ++o) {
    const auto &want = sent.obstacles[o].support, &have = got->obstacles[o].support;
    ASSERT_EQ(have.size(), want.size()) << "obstacle " << o;
    for (size_t i = 0; i < want.size(); ++i) {
      EXPECT_EQ(have[i].samples, want[i].samples);
      EXPECT_EQ(have[i].weights, want[i].weights);
      EXPECT_EQ(have[i].has_box, want[i].has_box);
      EXPECT_EQ(have[i].box_lo, want[i].box_lo);
      EXPECT_EQ(have[i].box_hi, want[i].box_hi);
      EXPECT_EQ(have[i].cells, want[i].cells);
    }
  }
  EXPECT_EQ(got->saturation_radius, sent.saturation_radius);
  EXPECT_EQ(got->distance_to_distributions, sent.distance_to_distributions);
  EXPECT_EQ(got->dr_centre, "distribution");
  EXPECT_EQ(got->dr_kernel_length, 1.25);
  ASSERT_EQ(got->attempts.size(), 1u);
  EXPECT_EQ(got->attempts[0].evaluation_errors, 7);
}

TEST(WireConvert, ASupportListOutOfOrderIsRefused) {
  msg::PlanResponseMsg m = toMsg(supportResponse(), "robot-7");
  ASSERT_TRUE(responseFromMsg(m).has_value());
  msg::PlanResponseMsg skipped = m;
  skipped.support()[1].step(2);  // obstacle 0: steps 0, 2
  EXPECT_FALSE(responseFromMsg(skipped).has_value());
  msg::PlanResponseMsg stranger = m;
  stranger.support()[2].obstacle(2);  // there are two obstacles
  EXPECT_FALSE(responseFromMsg(stranger).has_value());
}

}  // namespace
}  // namespace drcmpc::dds
