#include "wire/client_id_filter.h"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/topic/IContentFilter.hpp>

#include <cstdint>
#include <cstring>
#include <string>

namespace drcmpc::dds {
namespace {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

class ClientIdFilter final : public IContentFilter {
 public:
  explicit ClientIdFilter(std::string id) : id_(std::move(id)) {}
  void set(std::string id) { id_ = std::move(id); }

  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&,
                const GUID_t&) const override {
    // Encapsulation (4 bytes: CDR_BE 00 00, CDR_LE 00 01), then the string: a 4-byte length
    // counting the terminating NUL, then its bytes.
    if (payload.length < 8) return false;
    const auto* d = payload.data;
    const bool little = d[1] == 0x01;
    const std::uint32_t n = little ? (d[4] | d[5] << 8 | d[6] << 16 | std::uint32_t(d[7]) << 24)
                                   : (std::uint32_t(d[4]) << 24 | d[5] << 16 | d[6] << 8 | d[7]);
    if (n != id_.size() + 1 || 8u + n > payload.length) return false;
    return std::memcmp(d + 8, id_.data(), id_.size()) == 0;
  }

 private:
  std::string id_;
};

class ClientIdFilterFactory final : public IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char*, const char*, const TopicDataType*,
                                     const char* expression, const ParameterSeq& parameters,
                                     IContentFilter*& filter) override {
    // The expression is fixed; only the parameter (the client id) varies. An update of an
    // existing filter's parameters comes with that filter in `filter`.
    if (expression && std::strcmp(expression, kClientIdFilterExpression) != 0)
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    if (parameters.length() != 1) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    std::string id = parameters[0];
    if (id.size() >= 2 && id.front() == '\'' && id.back() == '\'') id = id.substr(1, id.size() - 2);
    if (filter)
      static_cast<ClientIdFilter*>(filter)->set(std::move(id));
    else
      filter = new ClientIdFilter(std::move(id));
    return ReturnCode_t::RETCODE_OK;
  }

  ReturnCode_t delete_content_filter(const char*, IContentFilter* filter) override {
    delete static_cast<ClientIdFilter*>(filter);
    return ReturnCode_t::RETCODE_OK;
  }
};

}  // namespace

IContentFilterFactory* clientIdFilterFactory() {
  static ClientIdFilterFactory factory;
  return &factory;
}

}  // namespace drcmpc::dds
