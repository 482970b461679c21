#pragma once
// The content filter that gives each DDS client only its own plan responses: a custom filter
// class, "client_id = %0" with the client's id as parameter 0, that reads client_id straight
// from the serialized PlanResponseMsg (its first member: a CDR string). Every participant of
// drcmpc registers it (dds::Participant does), so the service's response writer evaluates it for
// each matched reader and sends a response only to the client that asked.
//
// A custom class rather than Fast DDS's DDS SQL filter: that one needs the types' type objects,
// and fastddsgen 2.3's -typeobject code re-registers every type in every constructor (about
// 0.3 ms per plan response).
#include <fastdds/dds/topic/IContentFilterFactory.hpp>

namespace drcmpc::dds {

inline constexpr const char* kClientIdFilterClass = "DRCMPC_CLIENT_ID";
inline constexpr const char* kClientIdFilterExpression = "client_id = %0";

// One factory for the whole process (registered on every participant).
eprosima::fastdds::dds::IContentFilterFactory* clientIdFilterFactory();

}  // namespace drcmpc::dds
