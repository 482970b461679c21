#include "study/study_runner.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <tuple>

#include "core/sim/simulator.h"
#include "io/atomic_file.h"
#include "io/episode_log.h"
#include "io/json_read.h"
#include "io/process_pool.h"
#include "study/study_manifest.h"
#include "study/study_outputs.h"

namespace drcmpc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void removeTemporaries(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (isAtomicTemporary(e.path().filename().string())) fs::remove(e.path(), ec);
}

}  // namespace

double runCostWeight(const StudyConfig& c, const RunSpec& r) {
  const double obstacles = static_cast<double>(c.scenarios[r.scenario].scenario.obstacles.size());
  switch (r.setting.planner) {
    case PlannerKind::Drcmpc: {
      int ns = r.setting.ns.value_or(8);
      if (const DialModel* m = c.dial.modelByLabel(r.setting.model);
          m && m->model.kind == ModelReference::Kind::Fixture)
        ns = m->model.fixture_samples;
      return 100.0 * obstacles * obstacles * (1.0 + ns / 8.0);
    }
    case PlannerKind::Cmpc:
      return 2.0 * obstacles;
    case PlannerKind::Nmpc:
      break;
  }
  return obstacles;
}

StudyRunner::StudyRunner(StudyConfig config, StudyModels models, fs::path out)
    : config_(std::move(config)), models_(std::move(models)), out_(std::move(out)) {
  manifest_ = studyManifest(config_, models_);
  std::error_code ec;
  if (fs::exists(out_, ec) && !fs::is_directory(out_, ec))
    throw FieldError("--out", "'" + out_.string() + "' exists and is not a directory");
  std::optional<json> existing;
  try {
    existing = readManifest(out_);
  } catch (const FieldError& e) {
    throw FieldError("--out", e.what());
  }
  if (existing) {
    const std::string diff =
        firstDifference(manifestIdentity(*existing), manifestIdentity(manifest_));
    if (!diff.empty())
      throw FieldError("--out", "'" + out_.string() +
                                    "' holds a different study (first difference: " + diff +
                                    "); use another directory or the same configuration and model");
  } else if (fs::exists(out_, ec) && !fs::is_empty(out_, ec)) {
    throw FieldError("--out", "'" + out_.string() +
                                  "' is not empty and holds no study.json; use a new directory");
  }
}

std::optional<RunRow> StudyRunner::completedRow(const RunSpec& spec) const {
  const fs::path log = runLogPath(out_, spec.key);
  std::error_code ec;
  if (!fs::exists(log, ec)) return std::nullopt;
  const std::optional<int> ns = models_.nsOf(spec.setting);
  std::vector<json> records;
  try {
    JsonLines lines = readJsonLinesFile(log.string());
    if (lines.torn_lines > 0) return std::nullopt;
    records = std::move(lines.records);
    // The log is whole; its row, if it reads and is this run's, is the one it wrote.
    const fs::path row_file = runRowPath(out_, spec.key);
    if (fs::exists(row_file, ec)) {
      try {
        RunRow r = runRowFromJson(json_read::parseFile(row_file.string()), spec);
        if (!r.failed) return r;
      } catch (const std::exception&) {
      }
    }
    RunRow r = runRowFromLog(spec, config_, ns, records);
    writeFileAtomically(row_file.string(), toJson(r, true).dump() + "\n");
    return r;
  } catch (const std::exception&) {
    return std::nullopt;  // not a log this study can use: the run is done again
  }
}

StudyRunResult StudyRunner::run(const RunnerOptions& options) {
  const auto t0 = Clock::now();
  fs::create_directories(out_ / "runs");
  fs::create_directories(out_ / "rows");
  if (!fs::exists(out_ / "study.json"))
    writeFileAtomically((out_ / "study.json").string(), manifest_.dump(1) + "\n");
  removeTemporaries(out_ / "runs");
  removeTemporaries(out_ / "rows");

  const std::vector<RunSpec> all = enumerateRuns(config_);
  const std::vector<RunSpec> mine = shardRuns(all, options.shard);
  StudyRunResult result;
  result.study_runs = static_cast<int>(all.size());
  result.shard_runs = static_cast<int>(mine.size());
  std::vector<RunSpec> todo;
  for (const RunSpec& s : mine)
    if (completedRow(s))
      ++result.kept;
    else
      todo.push_back(s);
  // Expensive runs first, so that the last worker is not left alone with one.
  std::stable_sort(todo.begin(), todo.end(), [&](const RunSpec& a, const RunSpec& b) {
    return runCostWeight(config_, a) > runCostWeight(config_, b);
  });
  if (on_start) on_start(todo, result.kept);

  const int workers = std::max(
      1, std::min(options.jobs > 0 ? options.jobs : coreCount(), static_cast<int>(todo.size())));
  // In each worker process (after the fork): one Simulator per (model, planner configuration,
  // support), built on first use and reused, so that its NLPs are built once.
  std::map<std::tuple<int, std::string, std::string, DrSupport>, std::unique_ptr<Simulator>> sims;
  auto simulator = [&](const RunSpec& s) -> Simulator& {
    const PlannerSetting& p = s.setting;
    auto& sim = sims[{p.ns.value_or(0), p.model, p.variant, p.support}];
    if (!sim) {
      // NMPC plans without a model, but a Simulator is shared by every planner of a setting
      // group: give it the study's model as before.
      const StudyModel* m = models_.of(p);
      if (!m && models_.main) m = &*models_.main;
      sim = std::make_unique<Simulator>(config_.plannerConfigOf(p), m ? m->fitted : nullptr);
    }
    return *sim;
  };
  auto task = [&](int n) -> std::string {
    const RunSpec& spec = todo[static_cast<size_t>(n)];
    const auto start = Clock::now();
    json outcome = {{"failed", false}, {"error", ""}};
    try {
      const Scenario s = runScenario(config_, spec);
      EgoPolicy ego;
      ego.planner = spec.setting.planner;
      ego.epsilon = spec.setting.epsilon;
      ego.epsilon_from_model = spec.setting.epsilon_from_model;
      SimulationOptions opt;
      opt.steps = config_.steps;
      opt.behavior = spec.behavior;
      opt.seed = spec.seed;
      const Episode e = simulator(spec).run(s, ego, opt);
      const std::string text = episodeLogText(e);
      // The row comes from the log as written, exactly as a resume would recompute it.
      const RunRow row = runRowFromLog(spec, config_, models_.nsOf(spec.setting),
                                       parseJsonLines(text, spec.key).records);
      writeFileAtomically(runLogPath(out_, spec.key).string(), text);
      writeFileAtomically(runRowPath(out_, spec.key).string(), toJson(row, true).dump() + "\n");
    } catch (const std::exception& ex) {
      outcome = {{"failed", true}, {"error", ex.what()}};
    }
    outcome["seconds"] = secondsSince(start);
    return outcome.dump();
  };
  auto on_result = [&](int n, bool ok, const std::string& body) {
    const RunSpec& spec = todo[static_cast<size_t>(n)];
    RunOutcome outcome;
    outcome.spec = &spec;
    try {
      const json j = ok ? json::parse(body) : json{{"failed", true}, {"error", body}};
      outcome.failed = j.value("failed", true);
      outcome.error = j.value("error", "");
      outcome.seconds = j.value("seconds", 0.0);
    } catch (const std::exception& e) {
      outcome.failed = true;
      outcome.error = std::string("unreadable result from the worker: ") + e.what();
    }
    if (outcome.failed) {
      // Recorded, not fatal; the next invocation tries the run again.
      const RunRow row = failedRunRow(spec, config_, models_.nsOf(spec.setting), outcome.error);
      writeFileAtomically(runRowPath(out_, spec.key).string(), toJson(row, true).dump() + "\n");
    }
    ++result.ran;
    if (outcome.failed) ++result.failed;
    if (on_run) on_run(outcome);
  };
  runInProcesses(static_cast<int>(todo.size()), workers, task, on_result);

  const std::vector<RunRow> present = readRows(out_, all);
  result.complete = present.size() == all.size();
  writeStudyOutputs(out_, config_, present, result.complete);
  result.wall_seconds = secondsSince(t0);
  json timing = {{"wall_s", result.wall_seconds},
                 {"jobs", workers},
                 {"shard", std::to_string(options.shard.k) + "/" + std::to_string(options.shard.n)},
                 {"study_runs", result.study_runs},
                 {"shard_runs", result.shard_runs},
                 {"kept", result.kept},
                 {"ran", result.ran},
                 {"failed", result.failed},
                 {"complete", result.complete}};
  // Earlier invocations (a resumed study's) are kept, so that the total is known; a killed
  // invocation writes nothing, so its time is missing from the total.
  json history = json::array();
  try {
    const fs::path file = out_ / "timing.json";
    if (fs::exists(file)) {
      const json old = json_read::parseFile(file.string());
      if (old.contains("history") && old["history"].is_array()) history = old["history"];
    }
  } catch (const std::exception&) {
  }
  history.push_back(timing);
  double total = 0.0;
  for (const json& h : history) total += h.value("wall_s", 0.0);
  timing["history"] = history;
  timing["total_wall_s"] = total;
  writeFileAtomically((out_ / "timing.json").string(), timing.dump(1) + "\n");
  return result;
}

}  // namespace drcmpc
