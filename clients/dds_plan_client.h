#pragma once
// A DDS client of drcmpc-service: writes PlanRequestMsg on drcmpc/plan_request and reads its own
// PlanResponseMsg from drcmpc/plan_response. "Its own": the reader subscribes through a
// ContentFilteredTopic "client_id = %0" of the custom filter class of wire/client_id_filter.h,
// which Fast DDS 2.9 evaluates at the service's writer, so other clients' responses never reach
// this process. If the filter cannot be made, the reader takes every response and the client
// drops the others (filtered() says which).
// One request at a time: plan() blocks until the response with the request's id arrives.
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "core/planner/plan_types.h"
#include "idl/drcmpc.h"
#include "wire/dds_participant.h"

namespace drcmpc::clients {

class DdsPlanClient {
 public:
  // client_id: as wire/client_id.h allows; empty: "client-<pid>-<random>".
  DdsPlanClient(int domain, const std::string& profile_file, std::string client_id = "");
  ~DdsPlanClient();

  const std::string& clientId() const { return client_id_; }
  bool filtered() const { return filtered_; }
  // Waits until the service's request reader and response writer are both matched (a request
  // written earlier would be lost: the plan topics are volatile).
  bool waitForService(std::chrono::milliseconds timeout);
  // Sends the request (a request_id is made when it has none) and waits for its response.
  std::optional<msg::PlanResponseMsg> plan(PlanRequest request, const std::string& model,
                                           std::chrono::milliseconds timeout);

 private:
  std::string client_id_;
  bool filtered_ = false;
  std::uint64_t counter_ = 0;
  std::unique_ptr<dds::Participant> dds_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace drcmpc::clients
