// drcmpc-oracle-check: the independent oracle (docs/testing.md) on one plan written to files, for
// the tests whose plans come from another process (the embedded library, the container):
//
//   drcmpc-oracle-check --model MODEL.json --request REQUEST.json --response RESPONSE.json
//                       [--config PLANNER.json]
//
// The request is a plan request body as the service and drcmpc-client read it (io/wire_json.h),
// the response a plan response as they write it (io/plan_json.h), the configuration a planner
// configuration (default: config/planner.json of the source tree). Prints the verdict; exits 0
// when the plan passes (or its status is not `solved`: such an answer promises nothing the oracle
// checks, and it says so), 1 when it fails, 2 for bad input (a file missing or malformed, the
// message naming it).
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "config_view.h"
#include "io/command_line.h"
#include "io/model_json.h"
#include "io/plan_json.h"
#include "io/planner_config_json.h"
#include "io/wire_json.h"
#include "oracle.h"

namespace {

constexpr const char* kProgram = "drcmpc-oracle-check";

nlohmann::json readJsonFile(const std::string& what, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(what + " file " + path + ": cannot be read");
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error(what + " file " + path + ": " + e.what());
  }
}

// Reads a file with reader, naming the file in any error.
template <typename Reader>
auto readAs(const std::string& what, const std::string& path, Reader reader) {
  const nlohmann::json j = readJsonFile(what, path);
  try {
    return reader(j);
  } catch (const std::exception& e) {
    throw std::runtime_error(what + " file " + path + ": " + e.what());
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace drcmpc;
  const CommandLine a = parseCommandLine(
      kProgram, argc, argv, 1, {"--model", "--request", "--response", "--config"}, {"--help"});
  if (a.flag("--help")) {
    std::printf(
        "usage: %s --model MODEL.json --request REQUEST.json --response RESPONSE.json\n"
        "       [--config PLANNER.json]  (default %s)\n"
        "Checks a solved (or solved_soft) plan with the independent oracle (docs/testing.md).\n"
        "Exit 0: it passes, or the status is fallback/invalid (nothing to check); 1: it fails;\n"
        "2: bad input.\n",
        kProgram, DRCMPC_DEFAULT_PLANNER_CONFIG);
    return 0;
  }
  for (const char* required : {"--model", "--request", "--response"})
    if (!a.has(required)) usageError(kProgram, std::string(required) + " is required");
  if (!a.positional.empty()) usageError(kProgram, "unexpected argument " + a.positional.front());

  PlanRequest request;
  PlanResponse response;
  PlannerConfig config;
  CkmeModel model;
  try {
    request = readAs("request", a.get("--request"),
                     [](const nlohmann::json& j) { return wireRequestFromJson(j).request; });
    response = readAs("response", a.get("--response"), planResponseFromJson);
    config =
        readAs("config", a.get("--config", DRCMPC_DEFAULT_PLANNER_CONFIG), plannerConfigFromJson);
    if (request.planner != "nmpc") model = loadModelFile(a.get("--model"));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return 2;
  }
  if (!oracle::oracleChecks(response.status)) {
    std::printf("%s: status %s, not solved: nothing to check\n", response.request_id.c_str(),
                toString(response.status));
    return 0;
  }
  const oracle::OracleVerdict v =
      oracle::checkSolvedPlan(request.planner == "nmpc" ? nullptr : &model, request,
                              oracle::oracleConfig(config), response);
  oracle::appendTallyToLedger(kProgram);
  if (!v.ok) {
    std::printf("%s: FAILED: %s\n", response.request_id.c_str(), v.why.c_str());
    return 1;
  }
  std::printf("%s: ok (%s, %d obstacles, %zu DR steps recomputed)\n", response.request_id.c_str(),
              request.planner.c_str(), v.obstacles, v.dr.size());
  return 0;
}
