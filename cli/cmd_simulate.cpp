// drcmpc simulate: one closed-loop episode of a scenario, logged as JSON Lines, summary printed.
#include <cstdio>
#include <random>

#include "cli/args.h"
#include "cli/commands.h"
#include "core/sim/simulator.h"
#include "io/episode_log.h"
#include "io/scenario_json.h"

namespace drcmpc::cli {

int simulateCommand(int argc, char** argv) {
  const Args a = parse(argc, argv, 2,
                       {"--scenario", "--planner", "--behavior", "--epsilon", "--model", "--store",
                        "--config", "--seed", "--steps", "--out", "--deadline"});
  if (!a.has("--scenario")) usage("simulate needs --scenario FILE");
  if (!a.has("--out")) usage("simulate needs --out FILE.jsonl");
  if (!a.positional.empty()) usage("simulate takes no positional arguments");
  const Scenario base = loadScenarioFile(a.get("--scenario"));
  // Offline: no solve deadline unless asked for, so the outcome depends on the seed only.
  const double deadline = numberOption(a, "--deadline", 0.0);
  if (deadline < 0.0) usage("--deadline must be >= 0 seconds");
  const PlannerConfig config = offlineConfig(configFrom(a), deadline);
  auto model = modelFrom(a, config);

  EgoPolicy ego;
  try {
    setEgoDriver(ego, a.get("--planner", "nmpc"));
  } catch (const std::invalid_argument& e) {
    usage(std::string("--planner: ") + e.what());
  }
  if (a.has("--epsilon")) {
    if (a.get("--epsilon") == "model")
      ego.epsilon_from_model = true;
    else
      ego.epsilon = numberOption(a, "--epsilon", 0.0);
    if (ego.epsilon && *ego.epsilon < 0.0) usage("--epsilon must be >= 0 or 'model'");
  }
  SimulationOptions opt;
  opt.seed = countOption(a, "--seed", 1, 999999999999999999ull);
  if (a.has("--steps")) opt.steps = static_cast<int>(countOption(a, "--steps", 0, 100000));
  if (opt.steps && *opt.steps < 1) usage("--steps must be >= 1");
  if (a.has("--behavior")) {
    try {
      opt.behavior = obstacleBehaviorFromName(a.get("--behavior"));
    } catch (const std::invalid_argument& e) {
      usage(std::string("--behavior: ") + e.what());
    }
  }
  // A scenario with randomised initial conditions is drawn from the seed.
  std::mt19937_64 rng(opt.seed);
  const Scenario s = base.randomize.empty() ? base : sampleScenario(base, rng);

  Simulator sim(config, model);
  const Episode e = sim.run(s, ego, opt);
  writeEpisodeLog(e, a.get("--out"));
  std::fputs(episodeSummaryText(e).c_str(), stdout);
  std::printf("log: %s\n", a.get("--out").c_str());
  return 0;
}

}  // namespace drcmpc::cli
