#pragma once
// Planner configuration from JSON (config/planner.json). Every field is optional: absent fields
// keep the defaults of core/planner/planner_config.h. Unknown fields and bad values throw
// FieldError naming the field.
#include <nlohmann/json.hpp>

#include "core/planner/planner_config.h"
#include "io/json_field_error.h"

namespace drcmpc {

PlannerConfig plannerConfigFromJson(const nlohmann::json& j);
PlannerConfig loadPlannerConfigFile(const std::string& path);

}  // namespace drcmpc
