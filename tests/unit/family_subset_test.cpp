// The fixed 20-instance subset of the family of independent instances (bench/independent_instances.h,
// family_bench --count=20): the default (condensed) DR formulation gives a plan (solved or
// solved_soft) wherever the lifted form does, and every solved plan's exact bound is finite and
// within the constraint tolerance of zero.
//
// The lifted form is only planned where the condensed one gives no plan: the assertion is the
// implication "lifted plans => condensed plans", and the lifted solves are the slow half (the
// bench prints both on every instance). This binary does not link tuning/, so the solve limit is
// Ipopt's CPU time and outcomes do not depend on the machine's load (as in family_bench).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "bench/independent_instances.h"
#include "core/planner/planner.h"
#include "describe_response.h"
#include "io/model_json.h"
#include "oracle_gtest.h"

namespace drcmpc::test {
namespace {

constexpr std::uint64_t kSeed = 25;  // family_bench's default family
constexpr int kSubset = 20;

bool gavePlan(const PlanResponse& r) {
  return r.status == PlanStatus::Solved || r.status == PlanStatus::SolvedSoft;
}

// Planned cold; a solved plan must also pass the independent oracle (tests/oracle).
PlanResponse planCold(const IndependentInstance& inst, std::shared_ptr<const FittedCkme> model,
                      DrFormulation form) {
  PlannerConfig config;
  config.dr_formulation = form;
  config.dr_support = DrSupport::Samples;  // the one support both formulations have
  config.solver.max_cpu_time = 120.0;      // CPU seconds: an outcome, not a race with the clock
  PlanRequest request = inst.request;
  request.report_support = true;  // what the oracle checks the support against
  const PlanResponse r = makePlanner(PlannerKind::Drcmpc, config, model)->plan(request);
  oracle::expectOracleAccepts(&model->model(), request, config, r,
                              std::string(" (") + toString(form) + ")");
  return r;
}

class FamilySubset : public ::testing::TestWithParam<int> {};

TEST_P(FamilySubset, CondensedPlansWhereverLiftedDoes) {
  IndependentInstance inst = makeIndependentInstance(kSeed, GetParam());
  inst.model = modelFromJson(toJson(inst.model));  // what a user's model file gives
  SCOPED_TRACE("instance " + std::to_string(inst.id) + ": " + inst.describe());
  auto model = std::make_shared<const FittedCkme>(inst.model);
  const PlanResponse condensed = planCold(inst, model, DrFormulation::Condensed);
  ASSERT_NE(condensed.status, PlanStatus::Invalid) << describe(condensed);
  if (condensed.status == PlanStatus::Solved) {
    ASSERT_EQ(condensed.risk.size(), inst.request.obstacles.size());
    for (const auto& row : condensed.risk)
      for (double b : row)
        EXPECT_TRUE(std::isfinite(b) && b <= 1e-6) << b << ": " << describe(condensed);
  }
  if (gavePlan(condensed)) return;
  const PlanResponse lifted = planCold(inst, model, DrFormulation::Lifted);
  EXPECT_FALSE(gavePlan(lifted)) << "the lifted form plans (" << describe(lifted)
                                 << ") where the condensed one brakes: " << describe(condensed);
}

INSTANTIATE_TEST_SUITE_P(Seed25, FamilySubset, ::testing::Range(0, kSubset));

}  // namespace
}  // namespace drcmpc::test
