// drcmpc train: generate interaction data, fit the CKME, publish it as a new model version.
#include <cmath>
#include <cstdio>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/progress_bar.h"
#include "trainer/data_generation.h"
#include "trainer/model_update.h"

namespace drcmpc::cli {
namespace {

void printReport(const PublishedModel& p, const std::string& name, const ModelStore& store) {
  const TrainingOutcome& o = p.outcome;
  std::printf("model %s version %d in %s\n", name.c_str(), p.version, store.root().c_str());
  std::printf("data: %zu episodes (%d generated in %.1f s, %.1f episodes/s); fit %.1f s\n",
              o.data.size(), o.generated_episodes, o.generate_seconds,
              o.generate_seconds > 0 ? o.generated_episodes / o.generate_seconds : 0.0,
              o.fit_seconds);
  std::printf(
      "held-out mean squared error [m^2] per step (CKME on the searched subset, median "
      "of random subsets, constant velocity):\n");
  std::printf("%4s %7s %7s %8s %8s %12s %12s %12s %9s\n", "i", "pairs", "test", "l_in", "l_out",
              "mse CKME", "mse random", "mse CV", "epsilon");
  for (const StepFitReport& r : o.report) {
    char eps[16] = "-";
    if (r.epsilon) std::snprintf(eps, sizeof eps, "%.4f", *r.epsilon);
    std::printf("%4d %7d %7d %8.3f %8.3f %12.5f %12.5f %12.5f %9s\n", r.i, r.pairs, r.test_pairs,
                r.input_length_scale, r.output_length_scale, r.mse_selected, r.mse_random_median,
                r.mse_constant_velocity, eps);
  }
}

// Held-out error of the paper's forms beside the defaults, same data (docs/problem.md section 4.3).
void printVariants(const TrainConfig& config, const TrainingOutcome& o) {
  const std::vector<InteractionEpisode> episodes = interactionEpisodes(o.data);
  std::printf(
      "\nforms compared on the same data (held-out MSE [m^2] at steps 4 and 8, CKME / "
      "constant velocity):\n");
  std::printf("%-12s %-26s %-15s %10s %10s %10s %10s\n", "output", "context", "frame", "ckme@4",
              "cv@4", "ckme@8", "cv@8");
  for (CkmeOutput output : {CkmeOutput::ResidualCv, CkmeOutput::Position})
    for (CkmeContext context : {CkmeContext::Paper, CkmeContext::PaperObstacleVelocity})
      for (CkmeFrame frame : {CkmeFrame::EgoRelativeX, CkmeFrame::Absolute}) {
        CkmeFitSpec spec = config.spec;
        spec.output = output;
        spec.context = context;
        spec.frame = frame;
        FitOptions fit = config.fit;
        fit.calibrate_epsilon = false;
        fit.random_subsets = 0;
        std::vector<StepFitReport> r;
        fitCkmeModel(episodes, spec, fit, &r);
        const StepFitReport& a = r.at(std::min<size_t>(3, r.size() - 1));
        const StepFitReport& b = r.back();
        std::printf("%-12s %-26s %-15s %10.5f %10.5f %10.5f %10.5f\n", toString(output),
                    toString(context), toString(frame), a.mse_selected, a.mse_constant_velocity,
                    b.mse_selected, b.mse_constant_velocity);
      }
}

}  // namespace

int trainCommand(int argc, char** argv) {
  const Args a = parse(argc, argv, 2, {"--config", "--store", "--name", "--threads"},
                       {"--if-missing", "--compare-forms"});
  if (!a.has("--config")) usage("train needs --config TRAIN.json");
  if (!a.has("--store")) usage("train needs --store DIR");
  if (!a.positional.empty()) usage("train takes no positional arguments");
  TrainConfig config = loadTrainConfigFile(a.get("--config"));
  if (a.has("--name")) config.name = a.get("--name");
  if (a.has("--threads")) {
    config.threads = static_cast<int>(countOption(a, "--threads", 1, 1024));
    if (config.threads < 1) usage("--threads must be >= 1");
    config.fit.threads = config.threads;
  }
  ModelStore::validateName(config.name);
  ModelStore store(a.get("--store"));
  if (a.flag("--if-missing") && store.has(config.name)) {
    std::printf("model %s exists (active version %d); nothing to do\n", config.name.c_str(),
                store.activeVersion(config.name));
    return 0;
  }
  ProgressBar bar;
  const PublishedModel p = trainAndPublish(
      store, config.name, config, [&](double f, const std::string& s) { bar.update(f, s); });
  bar.update(1.0, "done");
  printReport(p, config.name, store);
  if (a.flag("--compare-forms")) printVariants(config, p.outcome);
  return 0;
}

}  // namespace drcmpc::cli
