// drcmpc plan's table of the dial's range (cli/dial_table.h): a row per obstacle and step with
// both numbers when the response has them, nothing for planners without them.
#include <gtest/gtest.h>

#include <limits>
#include <sstream>

#include "cli/dial_table.h"

namespace drcmpc {
namespace {

TEST(DialTable, ARowPerObstacleAndStep) {
  PlanResponse r;
  r.obstacles = {{"lead", "ckme", {}, {}}, {"other", "ckme", {}, {}}};
  r.saturation_radius = {{0.75, std::numeric_limits<double>::infinity()}, {1.5, 2.5}};
  r.distance_to_distributions = {{0.125, 0.25}, {0.5, 0.0625}};
  const std::string t = dialTable(r);
  EXPECT_NE(t.find("obstacle lead\n"), std::string::npos) << t;
  EXPECT_NE(t.find("obstacle other\n"), std::string::npos) << t;
  std::istringstream lines(t);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string x; words >> x;) w.push_back(x);
    if (w.size() == 3 && w[0] != "step") rows.push_back(w);
  }
  ASSERT_EQ(rows.size(), 4u) << t;
  EXPECT_EQ(rows[0], (std::vector<std::string>{"1", "0.75", "0.125"}));
  EXPECT_EQ(rows[1], (std::vector<std::string>{"2", "-", "0.25"}));  // not finite
  EXPECT_EQ(rows[3], (std::vector<std::string>{"2", "2.5", "0.0625"}));
}

TEST(DialTable, NothingWithoutTheDial) {
  PlanResponse r;
  r.obstacles = {{"lead", "constant_velocity", {}, {}}};
  EXPECT_EQ(dialTable(r), "");
}

}  // namespace
}  // namespace drcmpc
