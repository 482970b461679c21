#include "service_oracle.h"

#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>

#include "io/model_json.h"
#include "io/plan_json.h"
#include "io/planner_config_json.h"
#include "io/wire_json.h"
#include "wire/dds_convert.h"

namespace drcmpc::test {

ServiceOracle::ServiceOracle(const ServiceProcess& svc) {
  std::ifstream in(svc.configPath());
  if (!in) throw std::runtime_error("cannot read " + svc.configPath());
  const nlohmann::json service = nlohmann::json::parse(in);
  config_ = loadPlannerConfigFile(service.at("planner_config").get<std::string>());
  model_ = loadModelFile(svc.dir() + "/" + service.at("models").at("seed_file").get<std::string>());
}

oracle::OracleVerdict ServiceOracle::expectAccepts(const PlanRequest& request,
                                                   const PlanResponse& response,
                                                   const std::string& what) {
  if (oracle::oracleChecks(response.status)) ++checked_;
  return oracle::expectOracleAccepts(&model_, request, config_, response, what);
}

oracle::OracleVerdict ServiceOracle::expectAccepts(const nlohmann::json& request_body,
                                                   const nlohmann::json& response_body,
                                                   const std::string& what) {
  return expectAccepts(wireRequestFromJson(request_body).request,
                       planResponseFromJson(response_body), what);
}

oracle::OracleVerdict ServiceOracle::expectAccepts(const PlanRequest& request,
                                                   const msg::PlanResponseMsg& response,
                                                   const std::string& what) {
  const std::optional<PlanResponse> r = dds::responseFromMsg(response);
  if (!r) {
    ADD_FAILURE() << "the DDS response " << response.request_id()
                  << " does not convert to a PlanResponse" << what;
    return {};
  }
  return expectAccepts(request, *r, what);
}

}  // namespace drcmpc::test
