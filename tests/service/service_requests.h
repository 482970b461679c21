#pragma once
// Request bodies the service tests send: Scenario I (ego (0, 0.5, 0, 10), obstacle
// (10, 0.5, 0, 1)), the canonical snapshot of docs and demo.
#include <nlohmann/json.hpp>
#include <string>

namespace drcmpc::test {

// prefix followed by n ("c3"). Not "c" + std::to_string(n): GCC 12 warns (-Wrestrict, a false
// positive) on that form.
inline std::string tag(const std::string& prefix, long long n) {
  std::string s = prefix;
  s += std::to_string(n);
  return s;
}

inline nlohmann::json scenarioOneBody(const std::string& planner, const std::string& request_id,
                                      double ego_px = 0.0) {
  return {{"request_id", request_id},
          {"planner", planner},
          {"ego", {{"px", ego_px}, {"py", 0.5}, {"theta", 0.0}, {"v", 10.0}}},
          {"obstacles", nlohmann::json::array({{{"id", "obstacle-1"},
                                                {"px", ego_px + 10.0},
                                                {"py", 0.5},
                                                {"theta", 0.0},
                                                {"v", 1.0}}})}};
}

}  // namespace drcmpc::test
