#pragma once
// Runs a study (or one shard of it) into a directory (study/study_outputs.h for the files).
//
// Before anything is written, the configuration, the models and the directory are checked: a
// directory that already holds a different study is refused, naming the first field that
// differs. Then every run of the shard whose log exists and parses is kept (its row read, or
// recomputed from the log); the others run in `jobs` worker processes (io/process_pool.h; MUMPS
// is not thread-safe), each with its own Simulator reused from run to run. Each finished run writes
// its log and then its row, each atomically, so a process killed at any moment leaves complete runs
// and at most some temporaries, which the next invocation removes. A run that throws is
// recorded as failed (row with the error, no log) and tried again by the next invocation.
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "study/run_plan.h"
#include "study/run_row.h"
#include "study/study_config.h"
#include "study/study_models.h"

namespace drcmpc {

struct RunnerOptions {
  int jobs = 0;  // worker processes; 0: one per core
  Shard shard;
};

// Reported in the calling process after each run.
struct RunOutcome {
  const RunSpec* spec = nullptr;
  bool failed = false;
  std::string error;
  double seconds = 0.0;  // wall time of the run
};

struct StudyRunResult {
  int study_runs = 0;     // in the whole study
  int shard_runs = 0;     // in this shard
  int kept = 0;           // completed earlier and kept
  int ran = 0;            // run now
  int failed = 0;         // of those, failed
  bool complete = false;  // every run of the study is present in the directory
  double wall_seconds = 0.0;
};

// A rough relative cost of a run (DRCMPC far above CMPC above NMPC, more with more obstacles and
// samples): the runner starts expensive runs first, a progress bar weighs its estimate with it.
double runCostWeight(const StudyConfig& c, const RunSpec& r);

class StudyRunner {
 public:
  // Throws FieldError if the directory holds another study ("--out: ...").
  StudyRunner(StudyConfig config, StudyModels models, std::filesystem::path out);

  // Called once when the work is known (the runs to do, in the order they start; the number of
  // runs kept), then after every run.
  std::function<void(const std::vector<RunSpec>& todo, int kept)> on_start;
  std::function<void(const RunOutcome&)> on_run;

  StudyRunResult run(const RunnerOptions& options);

 private:
  // The row of a run whose log exists and parses (rewritten from the log if its row is lost).
  std::optional<RunRow> completedRow(const RunSpec& spec) const;

  StudyConfig config_;
  StudyModels models_;
  std::filesystem::path out_;
  nlohmann::json manifest_;
};

}  // namespace drcmpc
