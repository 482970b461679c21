#pragma once
// The oracle in GoogleTest: a check that EXPECTs a solved plan to pass, and the tally printed at
// the end of the test binary ("oracle: N solved plans checked ..."), so that every run's
// output says how many plans the oracle saw. Include it in one file of each test binary that uses
// the oracle.
#include <gtest/gtest.h>

#include <cerrno>
#include <iostream>
#include <string>

#include "config_view.h"
#include "oracle.h"

namespace drcmpc::oracle {

class OracleReport : public ::testing::Environment {
 public:
  void TearDown() override {
    std::cout << oracleSummary() << std::endl;
    appendTallyToLedger(program_invocation_short_name);  // glibc's basename of argv[0]
  }
};

inline ::testing::Environment* const kOracleReport =
    ::testing::AddGlobalTestEnvironment(new OracleReport);

// A response with status solved or solved_soft must pass the oracle (fallback and invalid promise
// nothing it checks).
// model: the one the planner was built from (ignored for NMPC). Returns the verdict.
inline OracleVerdict expectOracleAccepts(const CkmeModel* model, const PlanRequest& request,
                                         const PlannerConfig& config, const PlanResponse& response,
                                         const std::string& context = "") {
  if (!oracleChecks(response.status)) return {};
  const OracleVerdict v = checkSolvedPlan(request.planner == "nmpc" ? nullptr : model, request,
                                          oracleConfig(config), response);
  EXPECT_TRUE(v.ok) << request.planner << " " << request.request_id << " with "
                    << request.obstacles.size() << " obstacles" << context << ": " << v.why;
  return v;
}

}  // namespace drcmpc::oracle
