#pragma once
// One Fast DDS participant with the service's three topics, created from the loopback profile
// (config/dds/loopback.xml) and nothing else: the profile file is loaded and its participant
// QoS taken by name before the participant exists, and a QoS that would use the built-in
// transports (multicast on every interface) is refused. RAII: the destructor deletes every
// entity the participant contains. Shared by the service and its clients.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <string>

namespace drcmpc::dds {

inline constexpr const char* kProfileName = "drcmpc_loopback";
// ROS 2 topic names: ROS 2 maps its topic /drcmpc/plan_request to the DDS topic
// "rt/drcmpc/plan_request" (docs/ros2.md). The QoS of each topic is documented there too.
inline constexpr const char* kPlanRequestTopic = "rt/drcmpc/plan_request";
inline constexpr const char* kPlanResponseTopic = "rt/drcmpc/plan_response";
inline constexpr const char* kModelEventTopic = "rt/drcmpc/model_events";

class Participant {
 public:
  // Throws std::runtime_error naming what failed (profile file, QoS, entity).
  Participant(int domain, const std::string& profile_file);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* participant() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  eprosima::fastdds::dds::Topic* requestTopic() const { return request_topic_; }
  eprosima::fastdds::dds::Topic* responseTopic() const { return response_topic_; }
  eprosima::fastdds::dds::Topic* eventTopic() const { return event_topic_; }

  // Plan topics: reliable, volatile (a late joiner gets no stale plans), keep last 256.
  static eprosima::fastdds::dds::DataWriterQos planWriterQos();
  static eprosima::fastdds::dds::DataReaderQos planReaderQos();
  // Model events: reliable, transient local, keep last 16 (a late joiner sees recent ones).
  static eprosima::fastdds::dds::DataWriterQos eventWriterQos();
  static eprosima::fastdds::dds::DataReaderQos eventReaderQos();

 private:
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  eprosima::fastdds::dds::Topic* request_topic_ = nullptr;
  eprosima::fastdds::dds::Topic* response_topic_ = nullptr;
  eprosima::fastdds::dds::Topic* event_topic_ = nullptr;
};

}  // namespace drcmpc::dds
