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

// A training configuration (docs/training.md) that trains in about two seconds: four short
// episodes of data-generation Case I and a small search. Scenario paths are relative to
// config/train, the service's training_base_dir in these tests.
inline nlohmann::json tinyTrainConfig(int seed = 2) {
  return {{"format", "drcmpc-train/1"},
          {"name", "tiny"},
          {"seed", seed},
          {"data",
           {{"cases", {"../scenarios/data_case1.json"}},
            {"episodes", 4},
            {"steps", 20},
            {"threads", 1}}},
          {"fit",
           {{"samples", 8},
            {"search_budget", 40},
            {"random_subsets", 2},
            {"test_fraction", 0.25},
            {"epsilon",
             {{"calibrate", true}, {"resamples", 10}, {"contexts", 10}, {"confidence", 0.95}}}}}};
}

// One that runs for minutes (hundreds of episodes): for killing a job while it runs.
inline nlohmann::json longTrainConfig() {
  nlohmann::json c = tinyTrainConfig(3);
  c["data"]["episodes"] = 400;
  c["data"]["steps"] = 50;
  return c;
}

}  // namespace drcmpc::test
