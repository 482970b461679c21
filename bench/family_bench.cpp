// DRCMPC's two formulations (dr_formulation lifted and condensed) on the family of independent
// instances (bench/independent_instances.h): each instance planned cold, then a closed loop of
// --loop steps from it (the ego applies the plan's first control through the bicycle model, that
// is, it moves to the plan's x(1); the obstacles move at constant velocity; the planner keeps its
// warm start). Prints per formulation and phase the counts of solved / solved_soft / fallback
// (braking), iterations and time (median, p99), failed inner solves of the condensed rows
// (evaluation errors to Ipopt) and solved plans whose exact bound is not finite or above 1e-6;
// then the instances where condensed does worse than lifted.
//
// Every solve gets a long per-solve CPU limit (--cpu, default 60 s, instead of the planner's
// 0.5 s). This program does not link tuning/, so that Ipopt's max_cpu_time is process CPU time
// (with tuning/ it is a wall-clock deadline): outcomes and iterations then do not depend on the
// machine's load; times do.
//
//   build/bin/family_bench [--seed=25] [--count=300] [--loop=20] [--cpu=60]
//                          [--only=ID,ID,...] [--write=DIR] [--csv=FILE]
//                          [--form=lifted|condensed] [--print-level=N]
// --write=DIR also writes every instance as DIR/model-ID.json and DIR/request-ID.json (the
// files `drcmpc plan --model DIR/model-ID.json DIR/request-ID.json` reads).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "bench/independent_instances.h"
#include "core/planner/planner.h"
#include "core/risk/smoothed_certificate.h"
#include "io/model_json.h"
#include "io/plan_json.h"

namespace drcmpc {
namespace {

struct Options {
  std::uint64_t seed = 25;
  int count = 300;
  int loop = 20;
  double cpu = 60.0;
  std::set<int> only;
  std::string write_dir, csv;
  int print_level = 0;  // Ipopt's, for looking at one instance
  int forms = 3;        // bit 0: lifted, bit 1: condensed
};

// One plan() as the tables count it.
struct Outcome {
  PlanStatus status = PlanStatus::Invalid;
  int iterations = 0;
  double ms = 0.0;
  long failed_inner = 0;   // inner solves without a minimiser during this plan
  bool bound_bad = false;  // solved, but some exact bound not finite or above 1e-6
  std::string attempts;    // kind:status:iterations, ...
};

Outcome planOnce(Planner& planner, const PlanRequest& r, PlanResponse& resp) {
  const long failed0 = SmoothedCertificate::failedSolvesInProcess();
  resp = planner.plan(r);
  Outcome o;
  o.status = resp.status;
  o.iterations = resp.iterations;
  o.ms = resp.solve_ms;
  o.failed_inner = SmoothedCertificate::failedSolvesInProcess() - failed0;
  if (resp.status == PlanStatus::Solved)
    for (const auto& row : resp.risk)
      for (double b : row) o.bound_bad |= !(std::isfinite(b) && b <= 1e-6);
  for (const PlanAttempt& a : resp.attempts)
    o.attempts += (o.attempts.empty() ? "" : ", ") + a.kind + ":" + a.status + ":" +
                  std::to_string(a.iterations);
  return o;
}

// An instance's results with one formulation: the cold plan and the closed loop's plans.
struct Run {
  Outcome cold;
  std::vector<Outcome> loop;
  int loopFallbacks() const {
    return static_cast<int>(std::count_if(loop.begin(), loop.end(), [](const Outcome& o) {
      return o.status == PlanStatus::Fallback;
    }));
  }
};

Run runInstance(const IndependentInstance& inst, std::shared_ptr<const FittedCkme> model,
                DrFormulation form, const Options& opt) {
  PlannerConfig config;
  config.dr_formulation = form;
  // Both formulations on the one support they share (the lifted rows have no reachable cells).
  config.dr_support = DrSupport::Samples;
  config.solver.max_cpu_time = opt.cpu;
  config.solver.print_level = opt.print_level;
  auto planner = makePlanner(PlannerKind::Drcmpc, config, std::move(model));
  Run run;
  PlanResponse resp;
  run.cold = planOnce(*planner, inst.request, resp);
  PlanRequest r = inst.request;
  for (int k = 0; k < opt.loop && resp.states.size() >= 2; ++k) {
    r.ego = resp.states[1];  // = the model's step from x(0) under u(0) (the plan check's rule)
    r.u_prev = resp.controls[0];
    for (auto& ob : r.obstacles) ob.state = config.model.step(ob.state, Control::Zero());
    run.loop.push_back(planOnce(*planner, r, resp));
  }
  return run;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::ceil(q * static_cast<double>(v.size() - 1)))];
}

void printRow(const char* form, const char* phase, const std::vector<const Outcome*>& os) {
  int solved = 0, soft = 0, fallback = 0, bad = 0;
  long failed = 0;
  std::vector<double> it, ms;
  for (const Outcome* o : os) {
    solved += o->status == PlanStatus::Solved;
    soft += o->status == PlanStatus::SolvedSoft;
    fallback += o->status == PlanStatus::Fallback;
    bad += o->bound_bad;
    failed += o->failed_inner;
    it.push_back(o->iterations);
    ms.push_back(o->ms);
  }
  std::printf("| %s | %s | %zu | %d | %d | %d | %.0f / %.0f | %.1f / %.1f | %ld | %d |\n", form,
              phase, os.size(), solved, soft, fallback, quantile(it, 0.5), quantile(it, 0.99),
              quantile(ms, 0.5), quantile(ms, 0.99), failed, bad);
}

bool parse(int argc, char** argv, Options& opt) {
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&](const char* name) -> const char* {
      const std::string p = std::string("--") + name + "=";
      return a.rfind(p, 0) == 0 ? a.c_str() + p.size() : nullptr;
    };
    if (const char* v = value("seed")) {
      opt.seed = std::strtoull(v, nullptr, 10);
    } else if (const char* v = value("count")) {
      opt.count = std::atoi(v);
    } else if (const char* v = value("loop")) {
      opt.loop = std::atoi(v);
    } else if (const char* v = value("cpu")) {
      opt.cpu = std::atof(v);
    } else if (const char* v = value("only")) {
      std::stringstream ss(v);
      for (std::string id; std::getline(ss, id, ',');) opt.only.insert(std::atoi(id.c_str()));
    } else if (const char* v = value("write")) {
      opt.write_dir = v;
    } else if (const char* v = value("csv")) {
      opt.csv = v;
    } else if (const char* v = value("print-level")) {
      opt.print_level = std::atoi(v);
    } else if (const char* v = value("form")) {
      opt.forms = std::string(v) == "lifted" ? 1 : std::string(v) == "condensed" ? 2 : 0;
      if (!opt.forms) {
        std::fprintf(stderr, "family_bench: --form must be lifted or condensed\n");
        return false;
      }
    } else {
      std::fprintf(stderr, "family_bench: unknown argument '%s'\n", a.c_str());
      return false;
    }
  }
  if (opt.count < 1 || opt.loop < 0 || !(opt.cpu > 0)) {
    std::fprintf(stderr, "family_bench: --count >= 1, --loop >= 0 and --cpu > 0 expected\n");
    return false;
  }
  return true;
}

int run(const Options& opt) {
  std::FILE* csv = opt.csv.empty() ? nullptr : std::fopen(opt.csv.c_str(), "w");
  if (csv)
    std::fprintf(csv,
                 "id,form,phase,step,status,iterations,ms,failed_inner,bound_bad,attempts,"
                 "instance\n");
  std::vector<Run> runs[2];  // lifted, condensed
  std::vector<IndependentInstance> used;
  const DrFormulation forms[2] = {DrFormulation::Lifted, DrFormulation::Condensed};
  for (int id = 0; id < opt.count; ++id) {
    if (!opt.only.empty() && !opt.only.count(id)) continue;
    IndependentInstance inst = makeIndependentInstance(opt.seed, id);
    // Plan what an ordinary model file holds: through the JSON reader, as a user's model would.
    inst.model = modelFromJson(toJson(inst.model));
    if (!opt.write_dir.empty()) {
      saveModelFile(inst.model, opt.write_dir + "/model-" + std::to_string(id) + ".json");
      writeFileAtomically(opt.write_dir + "/request-" + std::to_string(id) + ".json",
                          toJson(inst.request).dump(1) + "\n");
    }
    auto model = std::make_shared<const FittedCkme>(inst.model);
    for (int f = 0; f < 2; ++f) {
      runs[f].push_back(opt.forms & (1 << f) ? runInstance(inst, model, forms[f], opt) : Run{});
      if (csv) {
        const Run& r = runs[f].back();
        auto line = [&](const char* phase, int step, const Outcome& o) {
          std::fprintf(csv, "%d,%s,%s,%d,%s,%d,%.3f,%ld,%d,\"%s\",\"%s\"\n", id, toString(forms[f]),
                       phase, step, toString(o.status), o.iterations, o.ms, o.failed_inner,
                       o.bound_bad ? 1 : 0, o.attempts.c_str(), inst.describe().c_str());
        };
        line("cold", 0, r.cold);
        for (size_t k = 0; k < r.loop.size(); ++k) line("loop", static_cast<int>(k + 1), r.loop[k]);
        std::fflush(csv);
      }
    }
    used.push_back(std::move(inst));
  }
  if (csv) std::fclose(csv);

  std::printf("family seed %llu, %zu instances, closed loop of %d steps, max_cpu_time %.0f s\n\n",
              static_cast<unsigned long long>(opt.seed), used.size(), opt.loop, opt.cpu);
  std::printf(
      "| formulation | phase | plans | solved | solved_soft | fallback | iterations median / "
      "p99 | ms median / p99 | failed inner solves | solved with bound > 1e-6 or not finite "
      "|\n|---|---|---|---|---|---|---|---|---|---|\n");
  for (int f = 0; f < 2; ++f) {
    std::vector<const Outcome*> cold, loop;
    for (const Run& r : runs[f]) {
      cold.push_back(&r.cold);
      for (const Outcome& o : r.loop) loop.push_back(&o);
    }
    printRow(toString(forms[f]), "cold", cold);
    printRow(toString(forms[f]), "closed loop", loop);
  }

  // Where condensed does worse: it brakes where lifted plans, needs more iterations cold, or
  // brakes more often in the closed loop.
  int brakes = 0, more_iterations = 0, loop_brakes = 0;
  std::printf("\nInstances where condensed does worse than lifted:\n\n");
  for (size_t k = 0; k < used.size(); ++k) {
    const Run &lifted = runs[0][k], &cond = runs[1][k];
    std::vector<std::string> why;
    if (cond.cold.status == PlanStatus::Fallback && lifted.cold.status != PlanStatus::Fallback) {
      why.push_back("brakes cold, lifted " + std::string(toString(lifted.cold.status)));
      ++brakes;
    }
    if (cond.cold.iterations > lifted.cold.iterations) {
      why.push_back("cold iterations " + std::to_string(cond.cold.iterations) + " vs " +
                    std::to_string(lifted.cold.iterations));
      ++more_iterations;
    }
    if (cond.loopFallbacks() > lifted.loopFallbacks()) {
      why.push_back("loop brakes " + std::to_string(cond.loopFallbacks()) + " vs " +
                    std::to_string(lifted.loopFallbacks()));
      ++loop_brakes;
    }
    if (why.empty()) continue;
    std::printf("- %d (%s):", used[k].id, used[k].describe().c_str());
    for (size_t w = 0; w < why.size(); ++w) std::printf("%s %s", w ? ";" : "", why[w].c_str());
    std::printf("; condensed [%s]\n", cond.cold.attempts.c_str());
  }
  std::printf(
      "\ncondensed brakes cold where lifted plans: %d; more cold iterations: %d of %zu; more "
      "braking steps in the loop: %d\n",
      brakes, more_iterations, used.size(), loop_brakes);
  return 0;
}

}  // namespace
}  // namespace drcmpc

int main(int argc, char** argv) {
  drcmpc::Options opt;
  if (!drcmpc::parse(argc, argv, opt)) return 2;
  try {
    return drcmpc::run(opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "family_bench: %s\n", e.what());
    return 1;
  }
}
