#pragma once
// How the service talks to its planner processes (service/planner_worker.h): length-prefixed
// frames (io/fd_io.h) on a Unix stream socket, each one a CDR-serialised DDS type of idl/drcmpc.idl
// (the same fields as the JSON API, so nothing is lost on the way: -inf risk bounds stay -inf).
//   service -> worker: PlanRequestMsg, with model "name@version" exactly (or "" for none)
//   worker -> service: PlanResponseMsg
#include <string>

#include "idl/drcmpc.h"
#include "io/fd_io.h"  // writeFrame, readFrame: the frames these messages travel in

namespace drcmpc::service {

std::string encode(const msg::PlanRequestMsg& m);
std::string encode(const msg::PlanResponseMsg& m);
// Throw std::runtime_error on a malformed frame.
msg::PlanRequestMsg decodeRequest(const std::string& bytes);
msg::PlanResponseMsg decodeResponse(const std::string& bytes);

}  // namespace drcmpc::service
