#pragma once
// CKME model files (docs/model-format.md): {"format": "drcmpc-ckme/1", ...}. Reading validates
// everything (format tag, dimensions, finite numbers, positive length scales) and throws
// FieldError naming the field; writing is atomic (temporary file, fsync, rename).
#include <nlohmann/json.hpp>
#include <string>

#include "core/predict/ckme_model.h"
#include "io/atomic_file.h"  // writeFileAtomically, which this header used to declare
#include "io/json_field_error.h"

namespace drcmpc {

inline constexpr const char* kModelFormat = "drcmpc-ckme/1";

CkmeModel modelFromJson(const nlohmann::json& j);
nlohmann::json toJson(const CkmeModel& m);

CkmeModel loadModelFile(const std::string& path);
// Writes path atomically (io/atomic_file.h): a reader sees the old file or the new one, never a
// torn one.
void saveModelFile(const CkmeModel& m, const std::string& path);

}  // namespace drcmpc
