#include "study/study_config.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <set>

#include "core/sim/simulator.h"
#include "io/json_field_error.h"

namespace drcmpc {
namespace {

std::string shortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

std::string ModelReference::describe() const {
  switch (kind) {
    case Kind::None:
      return "none";
    case Kind::File:
      return "file " + path;
    case Kind::Store: {
      std::string s = "store " + path + " name " + name;
      if (version) {  // appended piece by piece: GCC 12's -Wrestrict misfires (bug 105329)
        s += '@';
        s += std::to_string(*version);
      }
      return s;
    }
    case Kind::Fixture:
      return "fixture N_s=" + std::to_string(fixture_samples) +
             " seed=" + std::to_string(fixture_seed);
  }
  return "none";
}

std::string PlannerSetting::name() const {
  std::string s = toString(planner);
  if (support == DrSupport::Reachable) s += "-reach";
  if (epsilon_from_model) s += "-emodel";
  if (epsilon) s += "-e" + shortNumber(*epsilon);
  if (ns) s += "-ns" + std::to_string(*ns);
  if (!model.empty()) s += "-m" + model;
  if (!variant.empty()) s += "-" + variant;
  return s;
}

PlannerSetting PlannerSetting::baseline(PlannerKind planner) {
  PlannerSetting p;
  p.planner = planner;
  return p;
}

PlannerSetting PlannerSetting::drcmpc(double epsilon, DrSupport support) {
  PlannerSetting p = baseline(PlannerKind::Drcmpc);
  p.epsilon = epsilon;
  p.support = support;
  return p;
}

PlannerSetting PlannerSetting::calibrated(DrSupport support) {
  PlannerSetting p = baseline(PlannerKind::Drcmpc);
  p.support = support;
  p.epsilon_from_model = true;
  return p;
}

PlannerSetting PlannerSetting::nsSweep(double epsilon, int ns) {
  PlannerSetting p = drcmpc(epsilon);
  p.ns = ns;
  return p;
}

PlannerSetting PlannerSetting::dial(double epsilon, DrSupport support, const std::string& model,
                                    const std::string& variant) {
  PlannerSetting p = drcmpc(epsilon, support);
  p.model = model;
  p.variant = variant;
  return p;
}

bool operator==(const PlannerSetting& a, const PlannerSetting& b) {
  return a.planner == b.planner && a.epsilon == b.epsilon && a.ns == b.ns &&
         a.support == b.support && a.epsilon_from_model == b.epsilon_from_model &&
         a.model == b.model && a.variant == b.variant;
}

bool operator!=(const PlannerSetting& a, const PlannerSetting& b) { return !(a == b); }

std::vector<PlannerSetting> StudyConfig::settings() const {
  std::vector<PlannerSetting> out = mainSettings();
  for (int ns : ns_sweep.samples) out.push_back(PlannerSetting::nsSweep(ns_sweep.epsilon, ns));
  for (const PlannerSetting& p : dialSettings())
    if (std::find(out.begin(), out.end(), p) == out.end()) out.push_back(p);
  return out;
}

std::vector<PlannerSetting> StudyConfig::mainSettings() const {
  std::vector<PlannerSetting> out;
  for (PlannerKind k : {PlannerKind::Nmpc, PlannerKind::Cmpc, PlannerKind::Drcmpc}) {
    bool listed = false;
    for (PlannerKind p : planners) listed = listed || p == k;
    if (!listed) continue;
    if (k != PlannerKind::Drcmpc) {
      out.push_back(PlannerSetting::baseline(k));
      continue;
    }
    for (DrSupport support : supports) {
      for (double e : epsilons) out.push_back(PlannerSetting::drcmpc(e, support));
      if (epsilon_model) out.push_back(PlannerSetting::calibrated(support));
    }
  }
  return out;
}

const DialModel* DialSweep::modelByLabel(const std::string& label) const {
  for (const DialModel& m : models)
    if (m.label == label) return &m;
  return nullptr;
}

const DialVariant* DialSweep::variantByLabel(const std::string& label) const {
  for (const DialVariant& v : variants)
    if (v.label == label) return &v;
  return nullptr;
}

std::vector<PlannerSetting> StudyConfig::dialSettings() const {
  std::vector<PlannerSetting> out;
  bool dr = false;
  for (PlannerKind p : planners) dr = dr || p == PlannerKind::Drcmpc;
  if (!dr) return out;
  std::vector<std::string> models = {""}, variants = {""};
  for (const DialModel& m : dial.models) models.push_back(m.label);
  for (const DialVariant& v : dial.variants) variants.push_back(v.label);
  for (const std::string& m : models)
    for (const std::string& v : variants)
      for (DrSupport support : dial.supports)
        for (double e : dial.epsilons) out.push_back(PlannerSetting::dial(e, support, m, v));
  return out;
}

std::vector<double> StudyConfig::sweepEpsilons(DrSupport support) const {
  std::set<double> out(epsilons.begin(), epsilons.end());
  if (std::find(dial.supports.begin(), dial.supports.end(), support) != dial.supports.end())
    out.insert(dial.epsilons.begin(), dial.epsilons.end());
  return {out.begin(), out.end()};
}

int StudyConfig::runsOf(const PlannerSetting& p) const {
  if (p.ns) return ns_sweep.runs;
  const std::vector<PlannerSetting> main = mainSettings();
  if (std::find(main.begin(), main.end(), p) != main.end()) return runs;
  if (const DialModel* m = dial.modelByLabel(p.model); m && m->runs) return *m->runs;
  return dial.runs;
}

bool StudyConfig::runsIn(const PlannerSetting& p, const StudyScenario& s) const {
  if (p.ns) return s.label == ns_sweep.scenario;
  const DialModel* m = dial.modelByLabel(p.model);
  return !m || m->scenarios.empty() ||
         std::find(m->scenarios.begin(), m->scenarios.end(), s.label) != m->scenarios.end();
}

PlannerConfig StudyConfig::plannerConfigOf(const PlannerSetting& p) const {
  PlannerConfig config = effectivePlannerConfig();
  if (const DialVariant* v = dial.variantByLabel(p.variant))
    config = offlineConfig(v->planner_config, solver_deadline_s.value_or(0.0));
  config.dr_support = p.support;
  return config;
}

bool StudyConfig::needsModel() const {
  for (PlannerKind p : planners)
    if (p != PlannerKind::Nmpc) return true;
  return false;
}

PlannerConfig StudyConfig::effectivePlannerConfig() const {
  return offlineConfig(planner_config, solver_deadline_s.value_or(0.0));
}

bool StudyConfig::hasDeadline() const { return solver_deadline_s.has_value(); }

const StudyScenario* StudyConfig::scenarioByLabel(const std::string& label) const {
  for (const StudyScenario& s : scenarios)
    if (s.label == label) return &s;
  return nullptr;
}

std::optional<double> StudyConfig::figureEpsilon() const {
  bool dr = false;
  for (PlannerKind p : planners) dr = dr || p == PlannerKind::Drcmpc;
  const std::vector<double>& swept = epsilons.empty() ? dial.epsilons : epsilons;
  if (!dr || swept.empty()) return std::nullopt;
  if (figure_epsilon) return figure_epsilon;
  for (double e : swept)
    if (e == 0.1) return e;
  return swept.front();
}

void StudyConfig::validateDial() const {
  auto fail = [](const std::string& field, const std::string& why) {
    throw FieldError(field, why);
  };
  bool dr = false;
  for (PlannerKind p : planners) dr = dr || p == PlannerKind::Drcmpc;
  if (!dr) fail("dial", "needs drcmpc among the planners");
  if (dial.runs < 1 || dial.runs > runs) fail("dial.runs", "must be in [1, runs]");
  std::set<double> eps;
  for (size_t e = 0; e < dial.epsilons.size(); ++e) {
    const std::string f = "dial.epsilons[" + std::to_string(e) + "]";
    if (!std::isfinite(dial.epsilons[e]) || dial.epsilons[e] < 0.0)
      fail(f, "must be a finite number >= 0");
    if (!eps.insert(dial.epsilons[e]).second) fail(f, "is listed twice");
    if (e > 0 && dial.epsilons[e] < dial.epsilons[e - 1])
      fail(f, "must not be below the one before it (the dial is listed in ascending order)");
  }
  if (dial.epsilons.size() < 2) fail("dial.epsilons", "needs at least two epsilons");
  if (dial.supports.empty()) fail("dial.supports", "needs at least one support");
  for (size_t k = 0; k < dial.supports.size(); ++k)
    for (size_t l = 0; l < k; ++l)
      if (dial.supports[k] == dial.supports[l])
        fail("dial.supports[" + std::to_string(k) + "]", "is listed twice");
  // Labels become part of file names: letters, digits, '.', '_' only (no '-': it separates the
  // parts of a setting's name).
  std::set<std::string> labels;
  auto check_label = [&](const std::string& f, const std::string& l) {
    bool ok = !l.empty() && l.size() <= 40;
    for (char ch : l)
      ok = ok && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '.');
    if (!ok) fail(f + ".label", "must be 1-40 letters, digits, '_' or '.', got '" + l + "'");
    if (!labels.insert(l).second) fail(f + ".label", "'" + l + "' is not unique");
  };
  for (size_t m = 0; m < dial.models.size(); ++m) {
    const std::string f = "dial.models[" + std::to_string(m) + "]";
    const DialModel& dm = dial.models[m];
    check_label(f, dm.label);
    if (dm.model.kind == ModelReference::Kind::None) fail(f, "needs a model");
    if (dm.model.kind == ModelReference::Kind::Fixture &&
        (dm.model.fixture_samples < 1 || dm.model.fixture_samples > 4096))
      fail(f + ".fixture.samples", "must be in [1, 4096]");
    if (dm.runs && (*dm.runs < 1 || *dm.runs > runs)) fail(f + ".runs", "must be in [1, runs]");
    for (size_t k = 0; k < dm.scenarios.size(); ++k)
      if (!scenarioByLabel(dm.scenarios[k]))
        fail(f + ".scenarios[" + std::to_string(k) + "]",
             "'" + dm.scenarios[k] + "' is not a scenario label");
  }
  labels.clear();
  for (size_t v = 0; v < dial.variants.size(); ++v) {
    const std::string f = "dial.variants[" + std::to_string(v) + "]";
    const DialVariant& dv = dial.variants[v];
    check_label(f, dv.label);
    std::string err;
    if (!offlineConfig(dv.planner_config, 0.0).solver.isValid(&err))
      fail(f + ".planner_config.solver", err);
  }
}

void StudyConfig::validate() const {
  auto fail = [](const std::string& field, const std::string& why) {
    throw FieldError(field, why);
  };
  if (name.empty()) fail("name", "must not be empty");
  if (runs < 1 || runs > 100000) fail("runs", "must be in [1, 100000]");
  if (steps < 1 || steps > 100000) fail("steps", "must be in [1, 100000]");
  if (scenarios.empty()) fail("scenarios", "needs at least one scenario");
  std::set<std::string> labels, names;
  for (size_t s = 0; s < scenarios.size(); ++s) {
    const std::string f = "scenarios[" + std::to_string(s) + "]";
    const StudyScenario& sc = scenarios[s];
    if (sc.label.empty()) fail(f + ".label", "must not be empty");
    if (!labels.insert(sc.label).second) fail(f + ".label", "'" + sc.label + "' is not unique");
    if (!names.insert(sc.scenario.name).second)
      fail(f, "scenario name '" + sc.scenario.name + "' is used twice (run keys need it unique)");
    try {
      sc.scenario.validate();
    } catch (const std::invalid_argument& e) {
      fail(f + ".scenario", e.what());
    }
  }
  if (planners.empty()) fail("planners", "needs at least one of nmpc, cmpc, drcmpc");
  std::set<PlannerKind> kinds(planners.begin(), planners.end());
  if (kinds.size() != planners.size()) fail("planners", "lists a planner twice");
  const bool dr = kinds.count(PlannerKind::Drcmpc) > 0;
  if (dr && epsilons.empty() && !dial.enabled() && !epsilon_model)
    fail("epsilons", "drcmpc needs at least one epsilon (here, in the dial, or \"model\")");
  if (supports.empty()) fail("supports", "needs at least one support");
  for (size_t k = 0; k < supports.size(); ++k)
    for (size_t l = 0; l < k; ++l)
      if (supports[k] == supports[l])
        fail("supports[" + std::to_string(k) + "]", "is listed twice");
  std::set<double> eps;
  for (size_t e = 0; e < epsilons.size(); ++e) {
    const std::string f = "epsilons[" + std::to_string(e) + "]";
    if (!std::isfinite(epsilons[e]) || epsilons[e] < 0.0) fail(f, "must be a finite number >= 0");
    if (!eps.insert(epsilons[e]).second) fail(f, "is listed twice");
  }
  if (figure_epsilon && dr && !eps.count(*figure_epsilon) &&
      std::find(dial.epsilons.begin(), dial.epsilons.end(), *figure_epsilon) == dial.epsilons.end())
    fail("figure_epsilon", "must be one of the epsilons (or of the dial's)");
  if (behaviors.empty()) fail("behaviors", "needs at least one behaviour");
  std::set<ObstacleBehavior> bs(behaviors.begin(), behaviors.end());
  if (bs.size() != behaviors.size()) fail("behaviors", "lists a behaviour twice");
  if (needsModel() && model.kind == ModelReference::Kind::None)
    fail("model", "cmpc and drcmpc need a CKME model (a file, a store name or a fixture)");
  if (model.kind == ModelReference::Kind::Fixture &&
      (model.fixture_samples < 1 || model.fixture_samples > 4096))
    fail("model.fixture.samples", "must be in [1, 4096]");
  if (solver_deadline_s && (!std::isfinite(*solver_deadline_s) || *solver_deadline_s <= 0.0))
    fail("solver_deadline_s", "must be a finite number > 0");
  std::string err;
  if (!effectivePlannerConfig().solver.isValid(&err)) fail("planner_config.solver", err);
  std::set<std::string> setting_names;
  for (const PlannerSetting& p : settings())
    if (!setting_names.insert(p.name()).second)
      fail("dial", "two planner settings are named '" + p.name() +
                       "' (a dial label repeats another setting's name; choose another label)");
  for (size_t m = 0; m < mmd_planners.size(); ++m)
    if (!setting_names.count(mmd_planners[m]))
      fail("mmd.planners[" + std::to_string(m) + "]",
           "'" + mmd_planners[m] + "' is not one of the study's planner settings");
  if (dial.enabled()) validateDial();
  if (ns_sweep.enabled()) {
    if (!scenarioByLabel(ns_sweep.scenario))
      fail("ns_sweep.scenario", "'" + ns_sweep.scenario + "' is not a scenario label");
    if (ns_sweep.runs < 1 || ns_sweep.runs > runs) fail("ns_sweep.runs", "must be in [1, runs]");
    if (!std::isfinite(ns_sweep.epsilon) || ns_sweep.epsilon < 0.0)
      fail("ns_sweep.epsilon", "must be a finite number >= 0");
    std::set<int> ns;
    for (size_t k = 0; k < ns_sweep.samples.size(); ++k) {
      const std::string f = "ns_sweep.samples[" + std::to_string(k) + "]";
      if (ns_sweep.samples[k] < 1 || ns_sweep.samples[k] > 4096) fail(f, "must be in [1, 4096]");
      if (!ns.insert(ns_sweep.samples[k]).second) fail(f, "is listed twice");
    }
  }
}

}  // namespace drcmpc
