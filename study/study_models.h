#pragma once
// The CKME models a study plans with: the referenced one (a file, a store name, or a fixture
// made on the fly), and the N_s sweep's fixture models. Each is identified by a digest of its
// content, so that a study resumed or merged with another model is refused rather than mixed.
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "core/planner/planner_config.h"
#include "core/predict/fitted_ckme.h"
#include "study/study_config.h"

namespace drcmpc {

struct StudyModel {
  std::shared_ptr<const FittedCkme> fitted;
  std::string name;
  int version = 0;
  std::string digest;  // 16 hex digits: FNV-1a 64 of the model's canonical JSON
  int n_s = 0;         // samples of step 1
};

struct StudyModels {
  std::optional<StudyModel> main;              // none for an NMPC-only study
  std::map<int, StudyModel> by_ns;             // the N_s sweep's fixtures
  std::map<std::string, StudyModel> by_label;  // the dial's models (DialModel::label)

  // The model a setting plans with (none for NMPC, or when the study has none).
  const StudyModel* of(const PlannerSetting& p) const;
  std::optional<int> nsOf(const PlannerSetting& p) const;
};

// Loads every model the study needs; nothing is written (a missing store is an error, not
// created). Throws FieldError naming "model" (or "model.file", "model.store", "model.name").
StudyModels loadStudyModels(const StudyConfig& c);

std::string modelDigest(const CkmeModel& m);

}  // namespace drcmpc
