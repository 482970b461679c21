#include "service/dds_bridge.h"

#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <stdexcept>

#include "io/json_field_error.h"
#include "wire/client_id.h"
#include "wire/dds_convert.h"

namespace drcmpc::service {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

DdsBridge::DdsBridge(const DdsConfig& config, PlanGateway& gateway) : gateway_(gateway) {
  dds_ = std::make_unique<dds::Participant>(config.domain, config.profile);
  responses_ = dds_->publisher()->create_datawriter(dds_->responseTopic(),
                                                    dds::Participant::planWriterQos());
  events_ =
      dds_->publisher()->create_datawriter(dds_->eventTopic(), dds::Participant::eventWriterQos());
  // The reader last: a request may arrive as soon as it exists.
  requests_ = dds_->subscriber()->create_datareader(dds_->requestTopic(),
                                                    dds::Participant::planReaderQos(), this);
  if (!responses_ || !events_ || !requests_)
    throw std::runtime_error("dds: cannot create the service's readers and writers");
}

DdsBridge::~DdsBridge() {
  accepting_ = false;
  // No more callbacks into this object once the reader has no listener.
  if (requests_) requests_->set_listener(nullptr);
  dds_.reset();
}

void DdsBridge::publishModelEvent(const ModelEvent& e) {
  msg::ModelEventMsg m;
  m.event(e.event);
  m.name(e.name);
  m.version(e.version);
  m.previous_version(e.previous_version);
  m.time(e.time);
  events_->write(&m);
}

void DdsBridge::on_data_available(DataReader* reader) {
  msg::PlanRequestMsg sample;
  SampleInfo info;
  while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    WireRequest wire = dds::fromMsg(sample);
    const std::string client_id = wire.client_id;
    const std::string request_id = wire.request.request_id;
    if (!accepting_) {
      msg::PlanResponseMsg busy =
          dds::statusMsg(client_id, request_id, "busy", "the service is shutting down", "");
      responses_->write(&busy);
      continue;
    }
    PlanCall call;
    call.source = Source::Dds;
    call.client_id = client_id;
    call.blocking = false;  // this is Fast DDS's receive thread
    try {
      wire::checkClientId(client_id);
      if (!wire.model.empty()) call.model = wire::parseModelRef(wire.model);
    } catch (const FieldError& e) {
      msg::PlanResponseMsg bad =
          dds::statusMsg(client_id, request_id, "invalid", e.what(), e.field());
      responses_->write(&bad);
      continue;
    }
    call.request = std::move(wire.request);
    DataWriter* out = responses_;
    gateway_.submit(std::move(call), [out, client_id, request_id](PlanOutcome&& o) {
      msg::PlanResponseMsg m;
      if (o.kind == PlanOutcome::Kind::Answered)
        m = dds::toMsg(o.response, client_id);
      else
        m = dds::statusMsg(client_id, request_id, o.http_status == 503 ? "busy" : "invalid",
                           o.message, o.field);
      out->write(&m);
    });
  }
}

}  // namespace drcmpc::service
