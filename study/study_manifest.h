#pragma once
// DIR/study.json: what a study directory holds, written before the first run. It carries the
// configuration with everything inline (scenarios, planner configuration) and the digests of the
// models, so that a resume, a merge or a report needs nothing but the directory:
//   {"format": "drcmpc-study-manifest/1", "study": {...}, "model": {...} | null,
//    "ns_models": [{"n_s", "digest"}, ...]}
// Two directories hold the same study when their identities are equal: the manifest without
// the model reference (a file path or a store name: where the model came from does not matter,
// its digest does) and without the description.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "study/study_config.h"
#include "study/study_models.h"

namespace drcmpc {

inline constexpr const char* kManifestFormat = "drcmpc-study-manifest/1";

nlohmann::json studyManifest(const StudyConfig& c, const StudyModels& m);
nlohmann::json manifestIdentity(const nlohmann::json& manifest);
// "" when equal, otherwise the first field that differs ("study.runs").
std::string firstDifference(const nlohmann::json& a, const nlohmann::json& b,
                            const std::string& prefix = "");

// DIR/study.json, or none if DIR has none. Throws FieldError if it exists but is not a manifest.
std::optional<nlohmann::json> readManifest(const std::filesystem::path& dir);
StudyConfig configFromManifest(const nlohmann::json& manifest);
// The N_s of the study's model (none for an NMPC-only study).
std::optional<int> manifestModelNs(const nlohmann::json& manifest);

}  // namespace drcmpc
