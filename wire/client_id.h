#pragma once
// The one rule for a client id, on every path a request comes in by (HTTP body, DDS message,
// drcmpc-client's --client-id): 1 to 200 characters of [A-Za-z0-9_.:-]. Why so narrow: a DDS
// client passes its id as the parameter of the client_id content filter (wire/client_id_filter.h),
// between quotes, so it must hold no quote; and the id is written into every response log line,
// so it must hold nothing a reader of the log could mistake for structure.
#include <cstddef>
#include <string_view>

namespace drcmpc::wire {

inline constexpr std::size_t kMaxClientIdLength = 200;
inline constexpr const char* kClientIdRule = "1 to 200 characters of [A-Za-z0-9_.:-]";

bool isValidClientId(std::string_view id);

// Throws FieldError (field "client_id") naming the rule when id breaks it.
void checkClientId(std::string_view id);

}  // namespace drcmpc::wire
