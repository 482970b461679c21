#include "clients/dds_plan_client.h"

#include <unistd.h>

#include <algorithm>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <random>
#include <stdexcept>
#include <thread>

#include "wire/client_id.h"
#include "wire/client_id_filter.h"
#include "wire/dds_convert.h"

namespace drcmpc::clients {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

std::string makeClientId() {
  std::random_device rd;
  char buf[64];
  std::snprintf(buf, sizeof buf, "client-%d-%08x", static_cast<int>(::getpid()), rd());
  return buf;
}

}  // namespace

DdsPlanClient::DdsPlanClient(int domain, const std::string& profile_file, std::string client_id)
    : client_id_(client_id.empty() ? makeClientId() : std::move(client_id)) {
  // The id goes into the filter expression between quotes (wire/client_id.h says why the rule).
  if (!wire::isValidClientId(client_id_))
    throw std::invalid_argument("client id '" + client_id_ + "' must be " + wire::kClientIdRule);
  dds_ = std::make_unique<dds::Participant>(domain, profile_file);
  std::string filter_name = "drcmpc/plan_response/" + client_id_;
  ContentFilteredTopic* mine = dds_->participant()->create_contentfilteredtopic(
      filter_name, dds_->responseTopic(), dds::kClientIdFilterExpression, {client_id_},
      dds::kClientIdFilterClass);
  filtered_ = mine != nullptr;
  TopicDescription* source = mine ? static_cast<TopicDescription*>(mine)
                                  : static_cast<TopicDescription*>(dds_->responseTopic());
  reader_ = dds_->subscriber()->create_datareader(source, dds::Participant::planReaderQos());
  writer_ =
      dds_->publisher()->create_datawriter(dds_->requestTopic(), dds::Participant::planWriterQos());
  if (!reader_ || !writer_) throw std::runtime_error("dds: cannot create the client's endpoints");
}

DdsPlanClient::~DdsPlanClient() = default;

bool DdsPlanClient::waitForService(std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    PublicationMatchedStatus pub;
    SubscriptionMatchedStatus sub;
    writer_->get_publication_matched_status(pub);
    reader_->get_subscription_matched_status(sub);
    if (pub.current_count > 0 && sub.current_count > 0) return true;
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

std::optional<msg::PlanResponseMsg> DdsPlanClient::plan(PlanRequest request,
                                                        const std::string& model,
                                                        std::chrono::milliseconds timeout) {
  if (request.request_id.empty())
    request.request_id = client_id_ + "#" + std::to_string(++counter_);
  msg::PlanRequestMsg m = dds::toMsg(request, client_id_, model);
  if (!writer_->write(&m)) return std::nullopt;
  const auto until = std::chrono::steady_clock::now() + timeout;
  msg::PlanResponseMsg response;
  SampleInfo info;
  for (;;) {
    while (reader_->take_next_sample(&response, &info) == ReturnCode_t::RETCODE_OK) {
      // Without the filter, other clients' responses arrive too; stale ones of this client
      // (after an earlier timeout) carry another request_id.
      if (info.valid_data && response.client_id() == client_id_ &&
          response.request_id() == request.request_id)
        return response;
    }
    const auto left = until - std::chrono::steady_clock::now();
    if (left <= std::chrono::steady_clock::duration::zero()) return std::nullopt;
    const double secs = std::chrono::duration<double>(left).count();
    reader_->wait_for_unread_message(eprosima::fastrtps::Duration_t(secs));
  }
}

}  // namespace drcmpc::clients
