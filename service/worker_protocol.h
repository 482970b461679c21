#pragma once
// How the service talks to its planner processes (service/planner_worker.h): length-prefixed
// frames on a Unix stream socket, each one a CDR-serialised DDS type of idl/drcmpc.idl (the same
// fields as the JSON API, so nothing is lost on the way: -inf risk bounds stay -inf).
//   service -> worker: PlanRequestMsg, with model "name@version" exactly (or "" for none)
//   worker -> service: PlanResponseMsg
#include <string>

#include "idl/drcmpc.h"

namespace drcmpc::service {

// Frame: 4-byte little-endian length, then the bytes. false when the peer is gone.
bool writeFrame(int fd, const std::string& bytes);
bool readFrame(int fd, std::string& bytes);

std::string encode(const msg::PlanRequestMsg& m);
std::string encode(const msg::PlanResponseMsg& m);
// Throw std::runtime_error on a malformed frame.
msg::PlanRequestMsg decodeRequest(const std::string& bytes);
msg::PlanResponseMsg decodeResponse(const std::string& bytes);

}  // namespace drcmpc::service
