#include "service/model_ref.h"

#include "io/model_store.h"
#include "service/api_error.h"

namespace drcmpc::service {

ModelRef parseModelRef(const std::string& text) {
  ModelRef ref;
  const auto at = text.find('@');
  ref.name = text.substr(0, at);
  try {
    ModelStore::validateName(ref.name);
  } catch (const StoreError& e) {
    throw ApiError(400, "invalid_request", std::string("model: ") + e.what(), "model");
  }
  if (at != std::string::npos) {
    const std::string v = text.substr(at + 1);
    if (v.empty() || v.size() > 9 || v.find_first_not_of("0123456789") != std::string::npos ||
        std::stoi(v) < 1)
      throw ApiError(400, "invalid_request",
                     "model: the version after '@' must be a whole number >= 1, got '" + v + "'",
                     "model");
    ref.version = std::stoi(v);
  }
  return ref;
}

}  // namespace drcmpc::service
