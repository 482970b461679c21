#include "io/wire_json.h"

#include "io/json_field_error.h"
#include "io/plan_json.h"

namespace drcmpc {

WireRequest wireRequestFromJson(const nlohmann::json& j) {
  WireRequest w;
  if (auto m = j.find("model"); j.is_object() && m != j.end() && !m->is_null()) {
    if (!m->is_string()) throw FieldError("model", "must be a string");
    w.model = m->get<std::string>();
  }
  if (auto c = j.find("client_id"); j.is_object() && c != j.end() && !c->is_null()) {
    if (!c->is_string()) throw FieldError("client_id", "must be a string");
    w.client_id = c->get<std::string>();
  }
  w.request = planRequestFromJson(j);
  return w;
}

nlohmann::json statusResponseJson(const std::string& request_id, const std::string& status,
                                  const std::string& message, const std::string& field) {
  nlohmann::json j = {{"request_id", request_id}, {"status", status}, {"message", message}};
  if (!field.empty()) j["field"] = field;
  return j;
}

}  // namespace drcmpc
