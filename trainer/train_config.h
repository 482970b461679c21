#pragma once
// A training configuration (config/train/*.json, docs/training.md), format "drcmpc-train/1":
// which data to generate (the data-generation cases, episode count, seed) and how to fit the
// CKME (form, N_s, length scales, subset search, epsilon bootstrap). The resolved configuration
// (with the cases inline) is stored in every model's metadata, so a model can be refitted from
// its own file and data (trainer/model_update.h).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/planner/planner_config.h"
#include "core/sim/scenario.h"
#include "trainer/ckme_fit.h"

namespace drcmpc {

inline constexpr const char* kTrainFormat = "drcmpc-train/1";

struct TrainConfig {
  std::string name = "default";  // model name in the store (--name overrides)
  std::uint64_t seed = 1;
  // Data generation.
  std::vector<Scenario> cases;
  int episodes = 100;
  int steps = 0;    // per episode; 0: each case's own
  int threads = 0;  // 0: one per core (data generation and fit); never changes the result
  // Fit.
  CkmeFitSpec spec;
  FitOptions fit;
  PlannerConfig planner;                                   // the agents' MPCs in data generation
  nlohmann::json planner_json = nlohmann::json::object();  // as given, for toJson
};

// Reads a configuration; case entries are scenario file paths (relative to base_dir) or inline
// scenario objects. Throws FieldError naming the field; unknown fields are rejected.
TrainConfig trainConfigFromJson(const nlohmann::json& j, const std::string& base_dir = ".");
TrainConfig loadTrainConfigFile(const std::string& path);
// The resolved configuration: cases inline, every option explicit (threads omitted: it cannot
// change the result). trainConfigFromJson(toJson(c)) == c.
nlohmann::json toJson(const TrainConfig& c);

}  // namespace drcmpc
