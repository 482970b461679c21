// Plans a Scenario I snapshot in-process with DRCMPC: ego at (0, 0.5) heading east at 10 m/s, an
// obstacle 10 m ahead at 1 m/s. Prints the package version, then the response as JSON; with a
// second argument, also writes the request it planned there (JSON, as `drcmpc plan` reads it), so
// that a checker can recompute the plan from the same inputs.
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <memory>

#include "core/planner/planner.h"
#include "io/model_json.h"
#include "io/plan_json.h"

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: embed_plan MODEL.json [REQUEST_OUT.json]\n");
    return 2;
  }
  const drcmpc::PlannerConfig config;  // the library's defaults
  std::shared_ptr<const drcmpc::FittedCkme> model;
  try {
    model =
        std::make_shared<const drcmpc::FittedCkme>(drcmpc::loadModelFile(argv[1]), config.features);
  } catch (const std::exception& e) {  // a missing or malformed file: the message names it
    std::fprintf(stderr, "embed_plan: %s\n", e.what());
    return 2;
  }
  auto planner = drcmpc::makePlanner(drcmpc::PlannerKind::Drcmpc, config, model);

  drcmpc::PlanRequest request;
  request.request_id = "embed-scenario-1";
  request.planner = "drcmpc";
  request.ego = drcmpc::State(0.0, 0.5, 0.0, 10.0);
  request.obstacles.push_back({"obstacle-1", drcmpc::State(10.0, 0.5, 0.0, 1.0)});
  request.v_ref = 15.0;
  request.epsilon = 0.1;
  request.report_support = true;  // each step's support in the response, for a checker
  if (argc == 3 && !(std::ofstream(argv[2]) << drcmpc::toJson(request).dump() << "\n")) {
    std::fprintf(stderr, "embed_plan: cannot write %s\n", argv[2]);
    return 2;
  }

  const drcmpc::PlanResponse response = planner->plan(request);
  std::printf("drcmpc %s\n", DRCMPC_PACKAGE_VERSION);
  std::cout << drcmpc::toJson(response).dump() << "\n";
  return response.status == drcmpc::PlanStatus::Invalid ? 1 : 0;
}
