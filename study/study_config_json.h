#pragma once
// Study configuration files (config/studies/*.json, docs/study.md), format "drcmpc-study/1".
// Reading checks everything, names the failing field (FieldError "scenarios[1].randomize.
// obstacles[0].px_m.normal.std: must be >= 0") and reads the files it refers to (scenarios,
// planner configuration), but loads no model and writes nothing. Relative paths resolve against
// the directory of the study file.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "io/json_field_error.h"
#include "study/study_config.h"

namespace drcmpc {

inline constexpr const char* kStudyFormat = "drcmpc-study/1";

StudyConfig studyConfigFromJson(const nlohmann::json& j, const std::filesystem::path& base_dir);
StudyConfig loadStudyConfig(const std::string& path);

// The configuration with its scenarios and planner configuration inline (each scenario's
// randomize as the study draws it), so that reading it back needs no other file:
// studyConfigFromJson(toJson(c), any) describes the same study.
nlohmann::json toJson(const StudyConfig& c);

// "default" or "default@3" (a store name and an optional version).
void parseModelName(const std::string& text, const std::string& field, std::string& name,
                    std::optional<int>& version);

}  // namespace drcmpc
