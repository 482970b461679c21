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

// field: where the reference was given ("model", "dial.models[0]").
CkmeModel loadReferenced(const ModelReference& ref, const std::string& field) {
  namespace fs = std::filesystem;
  switch (ref.kind) {
    case ModelReference::Kind::File:
      try {
        return loadModelFile(ref.path);
      } catch (const std::exception& e) {
        throw FieldError(field + ".file", "'" + ref.path + "': " + e.what());
      }
    case ModelReference::Kind::Store: {
      std::error_code ec;
      if (!fs::is_directory(ref.path, ec))
        throw FieldError(field + ".store",
                         "no model store at '" + ref.path +
                             "' (make one with drcmpc train ... --store DIR --name NAME, or pass "
                             "--model FILE)");
      try {
        return ModelStore(ref.path).load(ref.name, ref.version);
      } catch (const StoreError& e) {
        throw FieldError(field + (e.kind() == StoreError::Kind::NotFound ? ".name" : ".store"),
                         "store '" + ref.path + "': " + e.what());
      }
    }
    case ModelReference::Kind::Fixture:
      return fixture(ref.fixture_samples, ref.fixture_seed);
    case ModelReference::Kind::None:
      break;
  }
  throw FieldError(field, "none given");
}

CkmeModel checkedHorizon(CkmeModel m, const PlannerConfig& pc, const std::string& field) {
  if (m.horizon != pc.horizon)
    throw FieldError(field, "its horizon " + std::to_string(m.horizon) +
                                " differs from the planner's " + std::to_string(pc.horizon));
  return m;
}

}  // namespace

std::string modelDigest(const CkmeModel& m) { return fnv1a64Hex(toJson(m).dump()); }

StudyModels loadStudyModels(const StudyConfig& c) {
  StudyModels out;
  const PlannerConfig pc = c.effectivePlannerConfig();
  if (c.model.kind != ModelReference::Kind::None) {
    out.main = fit(checkedHorizon(loadReferenced(c.model, "model"), pc, "model"), pc);
  }
  for (int ns : c.ns_sweep.samples) out.by_ns[ns] = fit(fixture(ns, c.ns_sweep.fixture_seed), pc);
  for (size_t k = 0; k < c.dial.models.size(); ++k) {
    const std::string f = "dial.models[" + std::to_string(k) + "]";
    const DialModel& dm = c.dial.models[k];
    out.by_label[dm.label] = fit(checkedHorizon(loadReferenced(dm.model, f), pc, f), pc);
  }
  return out;
}

const StudyModel* StudyModels::of(const PlannerSetting& p) const {
  if (p.planner == PlannerKind::Nmpc) return nullptr;
  if (p.ns) return &by_ns.at(*p.ns);
  if (!p.model.empty()) return &by_label.at(p.model);
  return main ? &*main : nullptr;
}

std::optional<int> StudyModels::nsOf(const PlannerSetting& p) const {
  const StudyModel* m = of(p);
  return m ? std::optional<int>(m->n_s) : std::nullopt;
}

}  // namespace drcmpc
