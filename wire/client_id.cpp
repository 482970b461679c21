#include "wire/client_id.h"

#include <algorithm>
#include <cctype>
#include <string>

#include "io/json_field_error.h"

namespace drcmpc::wire {

bool isValidClientId(std::string_view id) {
  return !id.empty() && id.size() <= kMaxClientIdLength &&
         std::all_of(id.begin(), id.end(), [](char c) {
           return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == ':' ||
                  c == '-';
         });
}

void checkClientId(std::string_view id) {
  if (!isValidClientId(id)) throw FieldError("client_id", std::string("must be ") + kClientIdRule);
}

}  // namespace drcmpc::wire
