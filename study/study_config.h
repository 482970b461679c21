#pragma once
// A Monte Carlo study (docs/problem.md section 7.4): which scenarios, planner
// settings and obstacle behaviours to cross, how many seeded runs of each, and with which CKME
// model. config/studies/*.json map onto this struct (study/study_config_json.h); docs/study.md
// explains every field.
//
// One run = (scenario, planner setting, behaviour, run index). Run r of a scenario draws its
// initial obstacle states from the scenario's randomisation with a generator seeded by
// (study seed, scenario, r) alone (study/run_plan.h): every planner and behaviour meets the same
// initial states (common random numbers), and no result depends on the job count, the shard or
// the order runs finish in. A "nominal" run per (scenario, planner setting) keeps the
// scenario's own initial states, with the scenario's figure behaviour: the paper's
// single-episode figures and claims 1-2 are about it.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/planner/planner.h"
#include "core/planner/planner_config.h"
#include "core/sim/behavior.h"
#include "core/sim/scenario.h"

namespace drcmpc {

// Where the CKME model comes from.
struct ModelReference {
  enum class Kind { None, File, Store, Fixture };
  Kind kind = Kind::None;
  std::string path;            // File: the model file; Store: the store's root directory
  std::string name;            // Store: the model's name
  std::optional<int> version;  // Store: a version number; none: the active version
  int fixture_samples = 8;     // Fixture: trainer/fixture_model.h made on the fly (N_s)
  std::uint64_t fixture_seed = 7;
  std::string describe() const;  // "file x.json", "store models name default@3", "fixture N_s=8"
};

struct StudyScenario {
  std::string label;   // how the report names it ("I", "II"); claims 1 and 2 look for these
  std::string source;  // the file it was read from ("" when inline); not part of its identity
  Scenario scenario;   // randomize holds the study's draws
  ObstacleBehavior figure_behavior = ObstacleBehavior::Neutral;  // of the nominal runs
};

// A planner as the study runs it: DRCMPC once per epsilon (and per N_s in the N_s sweep).
struct PlannerSetting {
  PlannerKind planner = PlannerKind::Nmpc;
  std::optional<double> epsilon;  // DRCMPC's MMD radius
  std::optional<int> ns;          // N_s sweep: a fixture model with this N_s (none: the study's)
  // DRCMPC: the ambiguity set's support (PlannerConfig::dr_support) and whether the radius is
  // the model's calibrated one (epsilon: "model", then `epsilon` is empty).
  DrSupport support = DrSupport::Samples;
  bool epsilon_from_model = false;
  // The dial sweep (DialSweep): the label of its model ("" : the study's own) and of its planner
  // configuration override ("": the study's planner_config as it is).
  std::string model;
  std::string variant;
  // "nmpc", "cmpc", "drcmpc-e0.1", "drcmpc-e0.1-ns16", "drcmpc-emodel", "drcmpc-reach-e0.1",
  // "drcmpc-e0.1-mns64-embedding": file-name safe, part of run keys (the samples' support keeps
  // the names it always had). A label: code that picks runs compares settings (==), never their
  // names.
  std::string name() const;

  // The settings a study runs (StudyConfig::settings), by what they are:
  static PlannerSetting baseline(PlannerKind planner);  // NMPC or CMPC (no radius, no support)
  static PlannerSetting drcmpc(double epsilon, DrSupport support = DrSupport::Samples);
  static PlannerSetting calibrated(DrSupport support = DrSupport::Samples);  // epsilon "model"
  static PlannerSetting nsSweep(double epsilon, int ns);  // on a fixture model of that N_s
  static PlannerSetting dial(double epsilon, DrSupport support, const std::string& model,
                             const std::string& variant);
};
bool operator==(const PlannerSetting& a, const PlannerSetting& b);
bool operator!=(const PlannerSetting& a, const PlannerSetting& b);

// Optional DRCMPC runs over fixture models of growing N_s, for the solve time against N_s
// (docs/problem.md section 8, claim 5). Fixture models, not the study's: the sweep measures
// computation, and one trained model has one N_s.
struct NsSweep {
  std::vector<int> samples;  // N_s values; empty: no sweep
  int runs = 2;
  std::string scenario;  // a scenario label
  ObstacleBehavior behavior = ObstacleBehavior::Neutral;
  double epsilon = 0.1;
  std::uint64_t fixture_seed = 7;
  bool enabled() const { return !samples.empty(); }
};

// The robustness dial (docs/study.md, "The dial"): DRCMPC across a range of epsilon, from 0 to
// past saturation, on each listed support, with the study's model and each listed model, with
// the study's planner configuration and each listed override of it. A cell equal to one of the
// main sweep's (the study's model, no override, an epsilon and support it runs) is not run twice:
// the main sweep's runs are that cell's. Claims per dial line: study/claims.h.
struct DialModel {
  std::string label;  // file-name safe, part of the setting's name ("ns64")
  ModelReference model;
  std::optional<int> runs;  // Monte Carlo runs per cell with this model; none: the dial's
  std::vector<std::string> scenarios;  // scenario labels it runs in; empty: every scenario
};
struct DialVariant {
  std::string label;                // file-name safe ("embedding")
  std::string planner_config_json;  // the override, as read: merged into the study's
  PlannerConfig planner_config;     // the study's planner_config with the override applied
};
struct DialSweep {
  std::vector<double> epsilons;  // empty: no dial
  std::vector<DrSupport> supports = {DrSupport::Samples};
  int runs = 10;  // Monte Carlo runs per (scenario, setting, behaviour); in a file: the study's
  std::vector<DialModel> models;      // besides the study's own
  std::vector<DialVariant> variants;  // besides the study's planner_config as it is
  bool enabled() const { return !epsilons.empty(); }
  const DialModel* modelByLabel(const std::string& label) const;
  const DialVariant* variantByLabel(const std::string& label) const;
};

struct StudyConfig {
  std::string name = "study";
  std::string description;
  std::uint64_t seed = 1;
  int runs = 25;             // per (scenario, planner setting, behaviour)
  int steps = 80;            // per episode (8 s at Ts = 0.1)
  bool nominal_runs = true;  // one unrandomised run per (scenario, planner setting)
  std::vector<StudyScenario> scenarios;
  std::vector<PlannerKind> planners;
  std::vector<double> epsilons = {0.05, 0.1, 0.2, 0.4, 0.8};  // DRCMPC's sweep
  // DRCMPC also at the model's calibrated radius (a setting "drcmpc-emodel" per support).
  bool epsilon_model = false;
  // DRCMPC's sweep is run once per support (same seeds): the report and the claims get the
  // support as a dimension.
  std::vector<DrSupport> supports = {DrSupport::Samples};
  std::optional<double> figure_epsilon;  // DRCMPC's setting in figures and claims 1-2
  std::vector<ObstacleBehavior> behaviors;
  ModelReference model;
  PlannerConfig planner_config;
  std::string planner_config_json = "{}";  // as read (the study's identity records it)
  // A per-solve deadline [s] for a real-time study. None (the default): offline, no deadline
  // (core/sim/simulator.h offlineConfig): Ipopt's deadline is wall-clock, so a solve that hits
  // it depends on the machine's load; without one, every outcome depends on the seed alone and
  // max_iter still bounds each solve.
  std::optional<double> solver_deadline_s;
  std::vector<std::string> mmd_planners = {"nmpc"};  // settings whose runs the MMD table uses
  NsSweep ns_sweep;
  DialSweep dial;

  // Every planner setting in run order: nmpc, cmpc, drcmpc per epsilon (then the N_s sweep's,
  // then the dial's cells that the main sweep does not run).
  std::vector<PlannerSetting> settings() const;
  // The main sweep's settings (nmpc, cmpc, drcmpc per support and epsilon, and "model"), without
  // the N_s sweep's and the dial's.
  std::vector<PlannerSetting> mainSettings() const;
  // The dial's settings, every cell (those the main sweep runs included), in the order of its
  // lines (model, variant, support) and epsilons.
  std::vector<PlannerSetting> dialSettings() const;
  // The epsilons DRCMPC runs at with the study's model and planner configuration on a support:
  // the main sweep's and the dial's (if the dial has that support), ascending.
  std::vector<double> sweepEpsilons(DrSupport support) const;
  // Monte Carlo runs per (scenario, behaviour) of a setting: `runs`, the dial's or its model's,
  // the N_s sweep's.
  int runsOf(const PlannerSetting& p) const;
  // Whether a setting runs in a scenario (the N_s sweep's in its scenario, a dial model's in its
  // scenarios, the others everywhere).
  bool runsIn(const PlannerSetting& p, const StudyScenario& s) const;
  // The planner configuration a setting runs with: effectivePlannerConfig() with its dial
  // variant's override and its support.
  PlannerConfig plannerConfigOf(const PlannerSetting& p) const;
  bool needsModel() const;
  // The planner configuration the runs use: offlineConfig(planner_config, solver_deadline_s).
  PlannerConfig effectivePlannerConfig() const;
  bool hasDeadline() const;
  const StudyScenario* scenarioByLabel(const std::string& label) const;
  // DRCMPC's epsilon in the figures and claims 1-2: figure_epsilon, else 0.1 if swept, else the
  // first epsilon (of the dial's when `epsilons` is empty; none without DRCMPC).
  std::optional<double> figureEpsilon() const;

  // Throws FieldError naming the field ("epsilons[2]: must be >= 0").
  void validate() const;

 private:
  void validateDial() const;
};

}  // namespace drcmpc
