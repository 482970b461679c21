#include "wire/dds_participant.h"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <stdexcept>

#include "idl/drcmpcPubSubTypes.h"
#include "wire/checked_dds_type.h"
#include "wire/client_id_filter.h"

namespace drcmpc::dds {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

Participant::Participant(int domain, const std::string& profile_file) {
  DomainParticipantFactory* factory = DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(profile_file) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("dds: cannot load the profile file '" + profile_file + "'");
  DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(kProfileName, qos) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("dds: '" + profile_file + "' has no participant profile '" +
                             kProfileName + "'");
  // Never the built-in transports: they announce the participant by multicast on every network
  // interface of the machine.
  if (qos.transport().use_builtin_transports || qos.transport().user_transports.empty())
    throw std::runtime_error("dds: profile '" + std::string(kProfileName) + "' in '" +
                             profile_file +
                             "' must set useBuiltinTransports false and a loopback transport");
  participant_ = factory->create_participant(domain, qos);
  if (!participant_)
    throw std::runtime_error("dds: cannot create a participant in domain " +
                             std::to_string(domain));
  auto fail = [&](const std::string& what) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    participant_ = nullptr;
    throw std::runtime_error("dds: cannot create " + what);
  };
  if (participant_->register_content_filter_factory(
          kClientIdFilterClass, clientIdFilterFactory()) != ReturnCode_t::RETCODE_OK)
    fail("the client_id content filter");
  // Type names as ROS 2 maps drcmpc_msgs/msg/X: "drcmpc_msgs::msg::dds_::X_" (idl/drcmpc.idl).
  // Checked: a malformed payload is dropped, not thrown into Fast DDS's thread.
  TypeSupport request_type(new CheckedType<drcmpc_msgs::msg::dds_::PlanRequest_PubSubType>());
  TypeSupport response_type(new CheckedType<drcmpc_msgs::msg::dds_::PlanResponse_PubSubType>());
  TypeSupport event_type(new CheckedType<drcmpc_msgs::msg::dds_::ModelEvent_PubSubType>());
  if (request_type.register_type(participant_) != ReturnCode_t::RETCODE_OK ||
      response_type.register_type(participant_) != ReturnCode_t::RETCODE_OK ||
      event_type.register_type(participant_) != ReturnCode_t::RETCODE_OK)
    fail("the types");
  request_topic_ = participant_->create_topic(kPlanRequestTopic, request_type.get_type_name(),
                                              TOPIC_QOS_DEFAULT);
  response_topic_ = participant_->create_topic(kPlanResponseTopic, response_type.get_type_name(),
                                               TOPIC_QOS_DEFAULT);
  event_topic_ =
      participant_->create_topic(kModelEventTopic, event_type.get_type_name(), TOPIC_QOS_DEFAULT);
  if (!request_topic_ || !response_topic_ || !event_topic_) fail("the topics");
  publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) fail("the publisher and subscriber");
}

Participant::~Participant() {
  if (!participant_) return;
  participant_->delete_contained_entities();
  participant_->unregister_content_filter_factory(kClientIdFilterClass);
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

namespace {

// Every topic is reliable and keeps the last `depth` samples; only durability differs.
template <typename Qos>
Qos reliableKeepLast(Qos q, DurabilityQosPolicyKind durability, int depth) {
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = durability;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
  return q;
}

}  // namespace

DataWriterQos Participant::planWriterQos() {
  return reliableKeepLast(DATAWRITER_QOS_DEFAULT, VOLATILE_DURABILITY_QOS, 256);
}

DataReaderQos Participant::planReaderQos() {
  return reliableKeepLast(DATAREADER_QOS_DEFAULT, VOLATILE_DURABILITY_QOS, 256);
}

DataWriterQos Participant::eventWriterQos() {
  return reliableKeepLast(DATAWRITER_QOS_DEFAULT, TRANSIENT_LOCAL_DURABILITY_QOS, 16);
}

DataReaderQos Participant::eventReaderQos() {
  return reliableKeepLast(DATAREADER_QOS_DEFAULT, TRANSIENT_LOCAL_DURABILITY_QOS, 16);
}

}  // namespace drcmpc::dds
