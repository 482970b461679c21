#pragma once
// Scenario files (config/scenarios/*.json, docs/scenarios.md): {"format": "drcmpc-scenario/1",
// ...}. States are {"px", "py", "theta", "v"} as in the plan API ([m], [m], [rad], [m/s]); every
// other quantity carries its unit in its name (v_ref_mps, t_s, d_safe_m2). Reading rejects
// unknown fields and bad values with a FieldError naming the field.
#include <nlohmann/json.hpp>
#include <string>

#include "core/sim/scenario.h"
#include "io/json_field_error.h"

namespace drcmpc {

inline constexpr const char* kScenarioFormat = "drcmpc-scenario/1";

Scenario scenarioFromJson(const nlohmann::json& j);
nlohmann::json toJson(const Scenario& s);
Scenario loadScenarioFile(const std::string& path);

// A random quantity: a number (fixed), {"uniform": [lo, hi]} or {"normal": {"mean", "std"},
// "min", "max"} (min/max optional clip bounds).
Distribution distributionFromJson(const nlohmann::json& j, const std::string& field);
nlohmann::json toJson(const Distribution& d);

}  // namespace drcmpc
