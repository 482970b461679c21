#pragma once
// A generated Fast DDS type support whose deserialize refuses a malformed payload instead of
// throwing. Fast CDR throws (BadParamException for a boolean byte other than 0 or 1, found by
// tests/fuzz/decoder_fuzz.cpp) and the code fastddsgen generates catches only
// NotEnoughMemoryException, so one bad message from any participant on the domain would leave
// the exception in Fast DDS's receive thread and end the service. Refused, the sample is
// dropped like any that does not deserialize.
#include <fastcdr/exceptions/Exception.h>

#include <exception>

namespace drcmpc::dds {

template <class Generated>
class CheckedType : public Generated {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return Generated::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    } catch (const std::exception&) {
      return false;
    }
  }
};

}  // namespace drcmpc::dds
