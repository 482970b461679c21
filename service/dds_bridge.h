#pragma once
// The DDS edge of the service: plan requests from drcmpc/plan_request go through the same
// PlanGateway as HTTP ones, and each answer is written on drcmpc/plan_response with the
// request's client_id (clients read them through a content filter on client_id, so each gets
// only its own). A full queue is answered at once with status "busy". Model activations are
// published on drcmpc/model_events.
#include <atomic>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <memory>

#include "service/metrics.h"
#include "service/model_registry.h"
#include "service/plan_gateway.h"
#include "service/service_config.h"
#include "wire/dds_participant.h"

namespace drcmpc::service {

class DdsBridge : public eprosima::fastdds::dds::DataReaderListener {
 public:
  DdsBridge(const DdsConfig& config, PlanGateway& gateway);
  ~DdsBridge() override;

  // Ignore requests from now on (shutdown); answers to those already admitted still go out.
  void stopAccepting() { accepting_ = false; }
  void publishModelEvent(const ModelEvent& event);

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;

 private:
  PlanGateway& gateway_;
  std::unique_ptr<dds::Participant> dds_;
  eprosima::fastdds::dds::DataReader* requests_ = nullptr;
  eprosima::fastdds::dds::DataWriter* responses_ = nullptr;
  eprosima::fastdds::dds::DataWriter* events_ = nullptr;
  std::atomic<bool> accepting_{true};
};

}  // namespace drcmpc::service
