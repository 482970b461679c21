#include "study/study_models.h"

#include <cstdio>
#include <filesystem>

#include "io/fnv1a.h"
#include "io/json_field_error.h"
#include "io/model_json.h"
#include "io/model_store.h"
#include "trainer/fixture_model.h"

namespace drcmpc {
namespace {

StudyModel fit(CkmeModel m, const PlannerConfig& pc) {
  StudyModel s;
  s.name = m.name;
  s.version = m.version;
  s.digest = modelDigest(m);
  s.n_s = m.steps.empty() ? 0 : static_cast<int>(m.steps.front().Z.rows());
  s.fitted = std::make_shared<const FittedCkme>(std::move(m), pc.features);
  return s;
}

CkmeModel fixture(int samples, std::uint64_t seed) {
  FixtureOptions o;
  o.samples = samples;
  o.seed = seed;
  CkmeModel m = makeFixtureModel(o);
  m.name = "fixture-ns" + std::to_string(samples);
  return m;
}

CkmeModel loadReferenced(const ModelReference& ref) {
  namespace fs = std::filesystem;
  switch (ref.kind) {
    case ModelReference::Kind::File:
      try {
        return loadModelFile(ref.path);
      } catch (const std::exception& e) {
        throw FieldError("model.file", "'" + ref.path + "': " + e.what());
      }
    case ModelReference::Kind::Store: {
      std::error_code ec;
      if (!fs::is_directory(ref.path, ec))
        throw FieldError("model.store",
                         "no model store at '" + ref.path +
                             "' (make one with drcmpc train ... --store DIR --name NAME, or pass "
                             "--model FILE)");
      try {
        return ModelStore(ref.path).load(ref.name, ref.version);
      } catch (const StoreError& e) {
        throw FieldError(e.kind() == StoreError::Kind::NotFound ? "model.name" : "model.store",
                         "store '" + ref.path + "': " + e.what());
      }
    }
    case ModelReference::Kind::Fixture:
      return fixture(ref.fixture_samples, ref.fixture_seed);
    case ModelReference::Kind::None:
      break;
  }
  throw FieldError("model", "none given");
}

}  // namespace

std::string modelDigest(const CkmeModel& m) { return fnv1a64Hex(toJson(m).dump()); }

StudyModels loadStudyModels(const StudyConfig& c) {
  StudyModels out;
  const PlannerConfig pc = c.effectivePlannerConfig();
  if (c.model.kind != ModelReference::Kind::None) {
    CkmeModel m = loadReferenced(c.model);
    if (m.horizon != pc.horizon)
      throw FieldError("model", "its horizon " + std::to_string(m.horizon) +
                                    " differs from the planner's " + std::to_string(pc.horizon));
    out.main = fit(std::move(m), pc);
  }
  for (int ns : c.ns_sweep.samples) out.by_ns[ns] = fit(fixture(ns, c.ns_sweep.fixture_seed), pc);
  return out;
}

}  // namespace drcmpc
