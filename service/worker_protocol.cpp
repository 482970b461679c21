#include "service/worker_protocol.h"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <stdexcept>

namespace drcmpc::service {
namespace {

template <class T>
std::string encodeAny(const T& m) {
  eprosima::fastcdr::FastBuffer buffer;
  eprosima::fastcdr::Cdr cdr(buffer);
  m.serialize(cdr);
  return std::string(buffer.getBuffer(), cdr.getSerializedDataLength());
}

template <class T>
T decodeAny(const std::string& bytes) {
  std::string copy = bytes;  // FastBuffer wants a mutable buffer
  eprosima::fastcdr::FastBuffer buffer(copy.data(), copy.size());
  eprosima::fastcdr::Cdr cdr(buffer);
  T m;
  try {
    m.deserialize(cdr);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("worker protocol: malformed frame: ") + e.what());
  }
  return m;
}

}  // namespace

std::string encode(const msg::PlanRequestMsg& m) { return encodeAny(m); }
std::string encode(const msg::PlanResponseMsg& m) { return encodeAny(m); }
msg::PlanRequestMsg decodeRequest(const std::string& b) {
  return decodeAny<msg::PlanRequestMsg>(b);
}
msg::PlanResponseMsg decodeResponse(const std::string& b) {
  return decodeAny<msg::PlanResponseMsg>(b);
}

}  // namespace drcmpc::service
