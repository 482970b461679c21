// Per-step solve time of NMPC, CMPC, DRCMPC, Scenario I (docs/problem.md section 7.1), closed loop:
// each benchmark iteration is one plan() of a receding-horizon episode (the ego applies u(0),
// obstacles move at constant velocity; the episode restarts every 20 steps). "warm" keeps the
// previous solution; "cold" forgets it before every solve. Counters: median / p90 solve time
// [ms] and mean Ipopt iterations, so that the figures are robust to a noisy shared machine.
// DRCMPC runs in both formulations (form 0: lifted, 1: condensed; PlannerConfig::dr_formulation),
// and condensed on both supports (support 0: samples, 1: reachable; PlannerConfig::dr_support).
// not_solved counts steps whose status is not `solved`, fallback those that braked.
//
//   build/bin/plan_bench --benchmark_counters_tabular=true
//   build/bin/plan_bench --benchmark_filter='planner:2/Ns:8/obstacles:1/warm:1' ...
//   build/bin/plan_bench --deadline=1000 ...    the per-solve deadline [s] (default: the planner's,
//                        0.5 s): with a long one the iterations do not depend on machine load, so
//                        two builds can be compared row by row
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "core/planner/planner.h"
#include "trainer/fixture_model.h"

namespace drcmpc {
namespace {

// --deadline=S, read before Google Benchmark sees the arguments; 0: the planner's own.
double g_deadline_s = 0.0;

std::shared_ptr<const FittedCkme> model(int samples) {
  static std::map<int, std::shared_ptr<const FittedCkme>> cache;
  auto& m = cache[samples];
  if (!m) {
    FixtureOptions o;
    o.samples = samples;
    m = std::make_shared<const FittedCkme>(makeFixtureModel(o));
  }
  return m;
}

PlanRequest start(PlannerKind kind, int obstacles) {
  PlanRequest r;
  r.planner = toString(kind);
  r.ego = State(0.0, 0.5, 0.0, 10.0);
  for (int o = 0; o < obstacles; ++o)
    r.obstacles.push_back(
        {"o" + std::to_string(o), State(10.0 + 10.0 * o, o % 2 ? 1.5 : 0.5, 0.0, 1.0)});
  return r;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

void BM_Plan(benchmark::State& state) {
  const auto kind = static_cast<PlannerKind>(state.range(0));
  const int samples = static_cast<int>(state.range(1));
  const int obstacles = static_cast<int>(state.range(2));
  const bool warm = state.range(3) != 0;
  PlannerConfig config;
  if (g_deadline_s > 0.0) config.solver.max_cpu_time = g_deadline_s;
  config.dr_formulation = state.range(4) == 0 ? DrFormulation::Lifted : DrFormulation::Condensed;
  // Explicit for every row (the default is the reachable support; the lifted rows have the
  // samples' only).
  config.dr_support = state.range(5) == 0 ? DrSupport::Samples : DrSupport::Reachable;
  auto planner = makePlanner(kind, config, kind == PlannerKind::Nmpc ? nullptr : model(samples));
  PlanRequest r = start(kind, obstacles);
  planner->plan(r);  // builds the NLP for this obstacle count outside the timing
  planner->resetWarmStart();
  std::vector<double> ms;
  double iterations = 0;
  int step = 0, not_solved = 0, fallback = 0;
  for (auto _ : state) {
    if (!warm) planner->resetWarmStart();
    const PlanResponse resp = planner->plan(r);
    ms.push_back(resp.solve_ms);
    iterations += resp.iterations;
    not_solved += resp.status != PlanStatus::Solved;
    fallback += resp.status == PlanStatus::Fallback;
    if (++step == 20 || resp.states.size() < 2) {
      step = 0;
      r = start(kind, obstacles);
      planner->resetWarmStart();
      continue;
    }
    r.ego = resp.states[1];
    r.u_prev = resp.controls[0];
    for (auto& ob : r.obstacles) ob.state = config.model.step(ob.state, Control::Zero());
  }
  state.counters["median_ms"] = quantile(ms, 0.5);
  state.counters["p90_ms"] = quantile(ms, 0.9);
  state.counters["p99_ms"] = quantile(ms, 0.99);
  state.counters["iters"] = iterations / static_cast<double>(ms.size());
  state.counters["not_solved"] = not_solved;
  state.counters["fallback"] = fallback;
  std::string label = toString(kind);
  if (kind == PlannerKind::Drcmpc)
    label += std::string(" ") + toString(config.dr_formulation) +
             (config.dr_support == DrSupport::Reachable ? " reachable" : "");
  state.SetLabel(label + (warm ? " warm" : " cold"));
}

void Args(benchmark::internal::Benchmark* b) {
  for (int warm : {1, 0}) {
    for (int obs : {1, 2, 4}) b->Args({0, 8, obs, warm, 0, 0});
    for (int ns : {8, 16, 32, 64, 128, 256})
      for (int obs : {1, 2, 4}) b->Args({1, ns, obs, warm, 0, 0});
    for (int form : {1, 0}) {
      for (int ns : {8, 16, 32, 64, 128, 256}) b->Args({2, ns, 1, warm, form, 0});
      for (int ns : {8, 32})
        for (int obs : {2, 4}) b->Args({2, ns, obs, warm, form, 0});
    }
    // The reachable support (condensed only), beside the samples' rows above.
    for (int ns : {8, 64, 256}) b->Args({2, ns, 1, warm, 1, 1});
    for (int obs : {2, 4}) b->Args({2, 8, obs, warm, 1, 1});
  }
  b->ArgNames({"planner", "Ns", "obstacles", "warm", "form", "support"})
      ->Iterations(40)
      ->Unit(benchmark::kMillisecond);
}
BENCHMARK(BM_Plan)->Apply(Args);

}  // namespace
}  // namespace drcmpc

int main(int argc, char** argv) {
  // Strip --deadline=S (Google Benchmark refuses arguments it does not know).
  int kept = 1;
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    if (arg.rfind("--deadline=", 0) == 0) {
      char* end = nullptr;
      drcmpc::g_deadline_s = std::strtod(arg.c_str() + 11, &end);
      if (*end != '\0' || !(drcmpc::g_deadline_s > 0.0)) {
        std::fprintf(stderr, "plan_bench: --deadline must be > 0 seconds\n");
        return 2;
      }
      continue;
    }
    argv[kept++] = argv[k];
  }
  argc = kept;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
