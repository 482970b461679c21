#include "wire/model_ref.h"

#include "io/json_field_error.h"
#include "io/model_store.h"

namespace drcmpc::wire {

ModelRef parseModelRef(const std::string& text) {
  ModelRef ref;
  const auto at = text.find('@');
  ref.name = text.substr(0, at);
  try {
    ModelStore::validateName(ref.name);
  } catch (const StoreError& e) {
    throw FieldError("model", e.what());
  }
  if (at != std::string::npos) {
    const std::string v = text.substr(at + 1);
    if (v.empty() || v.size() > 9 || v.find_first_not_of("0123456789") != std::string::npos ||
        std::stoi(v) < 1)
      throw FieldError("model",
                       "the version after '@' must be a whole number >= 1, got '" + v + "'");
    ref.version = std::stoi(v);
  }
  return ref;
}

}  // namespace drcmpc::wire
