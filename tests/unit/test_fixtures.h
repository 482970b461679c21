#pragma once
// Shared test fixtures. The CKME models come from simulated obstacle motion
// (trainer/fixture_model.h: an obstacle that yields to a closing ego), never random numbers.
#include <memory>

#include "core/planner/plan_types.h"
#include "core/planner/planner_config.h"
#include "core/predict/fitted_ckme.h"
#include "trainer/fixture_model.h"

namespace drcmpc::test {

inline std::shared_ptr<const FittedCkme> fixtureCkme(int samples = 8,
                                                     CkmeOutput output = CkmeOutput::ResidualCv,
                                                     CkmeFrame frame = CkmeFrame::EgoRelativeX) {
  FixtureOptions o;
  o.samples = samples;
  o.output = output;
  o.frame = frame;
  return std::make_shared<const FittedCkme>(makeFixtureModel(o));
}

// The default configuration with a generous solver deadline: Ipopt's deadline is wall-clock
// (docs/design.md), and these tests check correctness, not speed, on a shared machine where
// ctest runs tests in parallel.
inline PlannerConfig testConfig() {
  PlannerConfig c;
  c.solver.max_cpu_time = 60.0;
  return c;
}

// Scenario I at t = 0 (docs/problem.md section 7.1): ego (0, 0.5, 0, 10), obstacle (10, 0.5, 0, 1)
inline PlanRequest scenarioOneRequest(const std::string& planner) {
  PlanRequest r;
  r.request_id = "scenario-1";
  r.planner = planner;
  r.ego = State(0.0, 0.5, 0.0, 10.0);
  r.obstacles.push_back({"obstacle-1", State(10.0, 0.5, 0.0, 1.0)});
  return r;
}

}  // namespace drcmpc::test
