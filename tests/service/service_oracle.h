#pragma once
// The independent oracle (tests/oracle/, docs/testing.md) on the service's answers: the model the
// service plans with (the harness's fixture model file, the store's version 1) and the planner
// configuration its service.json names, read once from the service's folder. Every `solved` (and
// `solved_soft`) answer handed to it must pass; the tally is printed at the end of the test binary.
#include <nlohmann/json.hpp>
#include <string>

#include "core/planner/plan_types.h"
#include "core/planner/planner_config.h"
#include "core/predict/ckme_model.h"
#include "idl/drcmpc.h"
#include "oracle_gtest.h"
#include "service_process.h"

namespace drcmpc::test {

class ServiceOracle {
 public:
  // Reads svc's fixture model and planner configuration (call after the service's folder exists,
  // before or after start()).
  explicit ServiceOracle(const ServiceProcess& svc);

  // An HTTP exchange: the body as sent (a wire request) and the answer's body.
  oracle::OracleVerdict expectAccepts(const nlohmann::json& request_body,
                                      const nlohmann::json& response_body,
                                      const std::string& what = "");
  // A DDS exchange: the request as sent and the response sample (through wire/'s conversion).
  oracle::OracleVerdict expectAccepts(const PlanRequest& request,
                                      const msg::PlanResponseMsg& response,
                                      const std::string& what = "");
  oracle::OracleVerdict expectAccepts(const PlanRequest& request, const PlanResponse& response,
                                      const std::string& what = "");

  const CkmeModel& model() const { return model_; }
  const PlannerConfig& config() const { return config_; }
  // How many solved and solved_soft answers this oracle has checked.
  int checked() const { return checked_; }

 private:
  CkmeModel model_;
  PlannerConfig config_;
  int checked_ = 0;
};

}  // namespace drcmpc::test
