#include "study/run_plan.h"

#include <algorithm>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "io/fnv1a.h"

namespace drcmpc {
namespace {

// Mixes all 64 bits, so that nearby inputs give unrelated seeds (Steele et al.'s SplitMix64).
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

std::string runLabel(int run) {
  if (run == kNominalRun) return "nominal";
  char buf[16];
  std::snprintf(buf, sizeof buf, "r%03d", run);
  return buf;
}

}  // namespace

std::uint64_t runSeed(std::uint64_t study_seed, const std::string& scenario_name, int run) {
  return splitmix64(study_seed ^ fnv1a64(scenario_name + "#" + std::to_string(run)));
}

std::vector<RunSpec> enumerateRuns(const StudyConfig& c) {
  std::vector<RunSpec> out;
  auto add = [&](size_t s, const PlannerSetting& p, ObstacleBehavior b, int run) {
    RunSpec r;
    r.scenario = s;
    r.setting = p;
    r.behavior = b;
    r.run = run;
    const std::string& name = c.scenarios[s].scenario.name;
    r.seed = runSeed(c.seed, name, run);
    r.key = name + "." + p.name() + "." + toString(b) + "." + runLabel(run);
    out.push_back(std::move(r));
  };
  const std::vector<PlannerSetting> settings = c.settings();
  for (size_t s = 0; s < c.scenarios.size(); ++s)
    for (const PlannerSetting& p : settings) {
      if (!c.runsIn(p, c.scenarios[s])) continue;
      if (p.ns) {
        for (int r = 0; r < c.ns_sweep.runs; ++r) add(s, p, c.ns_sweep.behavior, r);
        continue;
      }
      const int runs = c.runsOf(p);
      for (ObstacleBehavior b : c.behaviors)
        for (int r = 0; r < runs; ++r) add(s, p, b, r);
      if (c.nominal_runs) add(s, p, c.scenarios[s].figure_behavior, kNominalRun);
    }
  std::sort(out.begin(), out.end(),
            [](const RunSpec& a, const RunSpec& b) { return a.key < b.key; });
  for (size_t k = 1; k < out.size(); ++k)
    if (out[k].key == out[k - 1].key)
      throw std::invalid_argument("study: two runs share the key '" + out[k].key + "'");
  return out;
}

Scenario runScenario(const StudyConfig& c, const RunSpec& r) {
  Scenario s = c.scenarios[r.scenario].scenario;
  if (r.nominal()) {
    s.randomize = Randomization{};
    return s;
  }
  std::mt19937_64 rng(r.seed);
  return sampleScenario(s, rng);
}

Shard parseShard(const std::string& text) {
  const size_t slash = text.find('/');
  auto whole = [](const std::string& s) {
    return !s.empty() && s.size() <= 6 && s.find_first_not_of("0123456789") == std::string::npos;
  };
  if (slash == std::string::npos || !whole(text.substr(0, slash)) || !whole(text.substr(slash + 1)))
    throw std::invalid_argument("--shard: must be k/n (e.g. 2/8), got '" + text + "'");
  Shard s{std::stoi(text.substr(0, slash)), std::stoi(text.substr(slash + 1))};
  if (s.n < 1 || s.n > 100000 || s.k < 1 || s.k > s.n)
    throw std::invalid_argument("--shard: needs 1 <= k <= n <= 100000, got '" + text + "'");
  return s;
}

std::vector<RunSpec> shardRuns(const std::vector<RunSpec>& runs, const Shard& s) {
  std::vector<RunSpec> out;
  for (size_t i = static_cast<size_t>(s.k - 1); i < runs.size(); i += static_cast<size_t>(s.n))
    out.push_back(runs[i]);
  return out;
}

}  // namespace drcmpc
