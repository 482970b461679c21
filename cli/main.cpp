// The `drcmpc` command: plan one request, make the fixture model, simulate, run a study and
// report on it, or run the demo.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/dial_table.h"
#include "core/planner/planner.h"
#include "io/json_read.h"
#include "io/model_json.h"
#include "io/plan_json.h"
#include "io/planner_config_json.h"
#include "trainer/fixture_model.h"

using namespace drcmpc;
using namespace drcmpc::cli;

namespace {

const char* kHelp = R"(drcmpc - distributionally robust contextual MPC

Usage:
  drcmpc plan [--model MODEL.json | --store DIR --model NAME[@V]] [--config PLANNER.json]
              REQUEST.json
      Plan one request (JSON, see docs/api.md) and print the response as JSON; for DRCMPC
      also, on stderr, each obstacle's saturation radius and distance to distributions per step.
      --model is needed for cmpc and drcmpc; use - for REQUEST.json to read stdin.
      Exit code 0 for solved/solved_soft/fallback, 2 for an invalid request or files.
  drcmpc fixture-model --out MODEL.json [--samples N] [--seed S] [--episodes E]
      Write the small CKME model made from simulated obstacle motion (the tests' fixture).
  drcmpc simulate --scenario FILE --out FILE.jsonl [--planner nmpc|cmpc|drcmpc|non_reactive|constant_velocity]
                  [--behavior neutral|cooperative|adversarial|constant_velocity]
                  [--epsilon E|model] [--model MODEL.json | --store DIR --model NAME[@V]]
                  [--config PLANNER.json]
                  [--seed S] [--steps K] [--deadline SECONDS]
      Run one closed-loop episode (config/scenarios/), write its log (docs/episode-log.md) and
      print the summary. A scenario with "randomize" is drawn from --seed. Solves have no
      deadline (results depend on the seed, not on machine load) unless --deadline is given.
  drcmpc train --config TRAIN.json --store DIR [--name NAME] [--threads T] [--if-missing]
               [--compare-forms]
      Generate interaction data (config/scenarios/data_case*.json), fit the CKME, publish it as
      a new version of NAME (default: the configuration's name) and activate it. --if-missing:
      do nothing when NAME already exists. --compare-forms: also print the held-out error of
      the other output forms, context variants and frames on the same data. docs/training.md.
  drcmpc study --config STUDY.json --out DIR [--jobs J] [--shard k/n] [--model MODEL.json]
      Run a Monte Carlo study (config/studies/, docs/study.md) into DIR: one episode log per
      run, summary.csv, summary.json, mmd.csv. Resumable: run it again with the same --out to
      finish an interrupted study. --jobs defaults to the number of cores; --shard runs a
      deterministic share; --model replaces the configuration's model with a file. Solves
      have no deadline unless the configuration sets solver_deadline_s.
  drcmpc study merge OUT DIR...
      Combine shard directories of one study into OUT (same result as an unsharded run).
  drcmpc report DIR
      Write DIR/report/index.html and report.md: figures, the MMD table, the claims table.
  drcmpc demo [--model MODEL.json] [--config PLANNER.json]
      Plan a Scenario I snapshot (ego (0, 0.5, 0, 10), obstacle (10, 0.5, 0, 1)) with each
      planner, 10 receding-horizon steps, and print a table.
  drcmpc --help | --version
)";

int cmdPlan(const Args& a) {
  if (a.positional.size() != 1) usage("plan needs exactly one REQUEST.json");
  const PlannerConfig config = configFrom(a);
  auto model = modelFrom(a, config);
  nlohmann::json req_json;
  try {
    if (a.positional[0] == "-") {
      std::stringstream text;
      text << std::cin.rdbuf();
      req_json = drcmpc::json_read::parseStrict(text.str());
    } else {
      std::ifstream in(a.positional[0]);
      if (!in) usage("cannot open " + a.positional[0]);
      std::stringstream text;
      text << in.rdbuf();
      req_json = drcmpc::json_read::parseStrict(text.str());
    }
  } catch (const nlohmann::json::parse_error& e) {
    std::cout << nlohmann::json{{"status", "invalid"},
                                {"field", "request"},
                                {"message", std::string("request is not valid JSON: ") + e.what()}}
                     .dump(2)
              << "\n";
    return 2;
  } catch (const FieldError& e) {  // a duplicate key
    std::cout << nlohmann::json{{"status", "invalid"}, {"field", e.field()}, {"message", e.what()}}
                     .dump(2)
              << "\n";
    return 2;
  }
  PlanResponse resp;
  try {
    const PlanRequest req = planRequestFromJson(req_json);
    PlannerSuite suite(config, model);
    resp = suite.plan(req);
  } catch (const FieldError& e) {
    resp.status = PlanStatus::Invalid;
    resp.field = e.field();
    resp.message = e.what();
    if (req_json.is_object() && req_json.contains("request_id") &&
        req_json["request_id"].is_string())
      resp.request_id = req_json["request_id"];
  }
  std::cout << toJson(resp).dump(2) << "\n";
  std::cerr << dialTable(resp);
  return resp.status == PlanStatus::Invalid ? 2 : 0;
}

int cmdFixture(const Args& a) {
  auto it = a.options.find("--out");
  if (it == a.options.end()) usage("fixture-model needs --out MODEL.json");
  FixtureOptions opt;
  opt.samples = static_cast<int>(countOption(a, "--samples", opt.samples, 100000));
  opt.seed = countOption(a, "--seed", opt.seed, 999999999999999999ull);
  opt.episodes = static_cast<int>(countOption(a, "--episodes", opt.episodes, 100000));
  if (opt.samples < 1 || opt.episodes < 1) usage("--samples and --episodes must be >= 1");
  saveModelFile(makeFixtureModel(opt), it->second);
  std::printf("wrote %s (N_s = %d, seed = %llu)\n", it->second.c_str(), opt.samples,
              static_cast<unsigned long long>(opt.seed));
  return 0;
}

int cmdDemo(const Args& a) {
  const PlannerConfig config = configFrom(a);
  auto model = modelFrom(a, config);
  if (!model) model = std::make_shared<const FittedCkme>(makeFixtureModel({}), config.features);
  std::printf(
      "Scenario I snapshot: ego (0, 0.5, 0, 10), obstacle (10, 0.5, 0, 1); model '%s' N_s=%d\n",
      model->model().name.c_str(), model->step(1).samples());
  std::printf("%-7s %-12s %6s %9s %9s %10s %10s %12s\n", "planner", "status", "iters", "ms(first)",
              "ms(warm)", "a(0)", "delta(0)", "max DR bound");
  for (const char* name : {"nmpc", "cmpc", "drcmpc"}) {
    PlannerSuite suite(config, model);
    PlanRequest r;
    r.planner = name;
    r.ego = State(0.0, 0.5, 0.0, 10.0);
    r.obstacles.push_back({"obstacle-1", State(10.0, 0.5, 0.0, 1.0)});
    PlanResponse first, last;
    double warm_ms = 0.0;
    const int steps = 10;
    for (int k = 0; k < steps; ++k) {
      const PlanResponse resp = suite.plan(r);
      if (k == 0)
        first = resp;
      else
        warm_ms += resp.solve_ms / (steps - 1);
      last = resp;
      if (resp.status == PlanStatus::Invalid) break;
      // Receding horizon: apply u(0), move the obstacle at constant velocity.
      r.ego = resp.states[1];
      r.u_prev = resp.controls[0];
      r.obstacles[0].state = config.model.step(r.obstacles[0].state, Control::Zero());
    }
    double max_bound = -1e300;
    for (const auto& row : first.risk)
      for (double b : row) max_bound = std::max(max_bound, b);
    char bound[32] = "-";
    if (!first.risk.empty()) std::snprintf(bound, sizeof bound, "%.3g", max_bound);
    std::printf("%-7s %-12s %6d %9.2f %9.2f %10.3f %10.3f %12s\n", name, toString(first.status),
                first.iterations, first.solve_ms, warm_ms,
                first.controls.empty() ? 0.0 : first.controls[0][0],
                first.controls.empty() ? 0.0 : first.controls[0][1], bound);
    if (last.status == PlanStatus::Invalid) std::printf("  %s\n", last.message.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
      !std::strcmp(argv[1], "help")) {
    std::fputs(kHelp, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::printf("drcmpc %s\n", DRCMPC_VERSION);
    return 0;
  }
  const std::string cmd = argv[1];
  try {
    if (cmd == "plan") return cmdPlan(parse(argc, argv, 2, {"--model", "--store", "--config"}));
    if (cmd == "fixture-model")
      return cmdFixture(parse(argc, argv, 2, {"--out", "--samples", "--seed", "--episodes"}));
    if (cmd == "simulate") return simulateCommand(argc, argv);
    if (cmd == "train") return trainCommand(argc, argv);
    if (cmd == "demo") return cmdDemo(parse(argc, argv, 2, {"--model", "--store", "--config"}));
    if (cmd == "study") return studyCommand(argc, argv);
    if (cmd == "report") return reportCommand(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drcmpc %s: %s\n", cmd.c_str(), e.what());
    return 2;
  }
  usage("unknown command '" + cmd + "'");
}
