// drcmpc study: run a Monte Carlo study (or a shard of it) into a directory, resumably; and
// drcmpc study merge: combine shard directories.
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/study_progress.h"
#include "io/process_pool.h"
#include "study/run_plan.h"
#include "study/study_config_json.h"
#include "study/study_merge.h"
#include "study/study_models.h"
#include "study/study_runner.h"

namespace drcmpc::cli {
namespace {

namespace fs = std::filesystem;

int mergeCommand(int argc, char** argv) {
  const Args a = parse(argc, argv, 3, {});
  if (a.positional.size() < 2) usage("study merge needs OUT and at least one DIR");
  std::vector<fs::path> dirs(a.positional.begin() + 1, a.positional.end());
  const MergeResult r = mergeStudies(a.positional[0], dirs);
  std::printf("merged %zu director%s into %s: %d of %d runs present (%d copied now, %d failed)\n",
              dirs.size(), dirs.size() == 1 ? "y" : "ies", a.positional[0].c_str(), r.present,
              r.study_runs, r.copied, r.failed);
  if (!r.complete()) {
    std::printf(
        "incomplete: %zu runs missing (first: %s); summary.* cover the runs present, "
        "mmd.csv is written once the study is complete\n",
        r.missing.size(), r.missing.front().c_str());
    return 1;
  }
  std::printf("complete: %s/summary.csv, summary.json, mmd.csv; next: drcmpc report %s\n",
              a.positional[0].c_str(), a.positional[0].c_str());
  return r.failed > 0 ? 1 : 0;
}

}  // namespace

int studyCommand(int argc, char** argv) {
  if (argc >= 3 && !std::strcmp(argv[2], "merge")) return mergeCommand(argc, argv);
  const Args a = parse(argc, argv, 2, {"--config", "--out", "--jobs", "--shard", "--model"});
  if (!a.has("--config")) usage("study needs --config STUDY.json");
  if (!a.has("--out")) usage("study needs --out DIR");
  if (!a.positional.empty()) usage("study takes no positional arguments (did you mean 'merge'?)");
  const int jobs = static_cast<int>(countOption(a, "--jobs", coreCount(), 4096));
  if (jobs < 1) usage("--jobs must be >= 1");
  Shard shard;
  if (a.has("--shard")) {
    try {
      shard = parseShard(a.get("--shard"));
    } catch (const std::invalid_argument& e) {
      usage(e.what());
    }
  }
  // Everything is read and checked before the output directory is touched.
  StudyConfig config = loadStudyConfig(a.get("--config"));
  if (a.has("--model")) {
    config.model = ModelReference{};
    config.model.kind = ModelReference::Kind::File;
    config.model.path = fs::absolute(a.get("--model")).lexically_normal().string();
  }
  const StudyModels models = loadStudyModels(config);
  StudyRunner runner(config, models, a.get("--out"));

  StudyProgress progress(config, jobs);
  runner.on_start = [&](const std::vector<RunSpec>& todo, int kept) { progress.start(todo, kept); };
  runner.on_run = [&](const RunOutcome& o) { progress.done(o); };
  const StudyRunResult r = runner.run({jobs, shard});
  progress.finish();

  const std::string out = a.get("--out");
  std::printf("study %s, shard %d/%d: %d runs (%d kept, %d run now, %d failed) in %.1f s wall\n",
              config.name.c_str(), shard.k, shard.n, r.shard_runs, r.kept, r.ran, r.failed,
              r.wall_seconds);
  if (r.complete)
    std::printf("complete: %s/summary.csv, summary.json, mmd.csv; next: drcmpc report %s\n",
                out.c_str(), out.c_str());
  else
    std::printf(
        "%s holds part of the study's %d runs: combine the shards with "
        "drcmpc study merge OUT DIR...\n",
        out.c_str(), r.study_runs);
  return r.failed > 0 ? 1 : 0;
}

}  // namespace drcmpc::cli
