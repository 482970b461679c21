#pragma once
// The bad-input corpus of the plan request: every field of POST /v1/plan's body and of the DDS
// PlanRequest_ (idl/drcmpc.idl), each with its bad values (missing, wrong type, NaN, Inf, out of
// range, too long, too many), as data. One entry is (field path, bad value, the field the
// refusal must name). The same entry is sent over HTTP and over DDS
// (tests/service/service_bad_input_test.cpp); where a transport cannot carry the value, the
// entry says why (not_http, not_dds) and that transport does not send it.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "idl/drcmpc.h"

namespace drcmpc::test {

struct BadValue {
  enum class Kind {
    Number,         // a double: NaN and Inf included
    Text,           // a string
    Json,           // any JSON value in the field's place: a wrong type, null
    Missing,        // the field left out
    Obstacles,      // the obstacle list replaced by `count` distinct, valid obstacles
    CopyObstacle,   // obstacles[0] appended again (a duplicate id)
    DuplicateKey,   // the field's key written twice in the JSON object
    NumberAndModel  // DDS: has_epsilon with a number and epsilon_from_model, both set
  };
  Kind kind = Kind::Number;
  double number = 0.0;
  std::string text;
  nlohmann::json json_value;
  std::size_t count = 0;

  // For the test's messages: "NaN", "\"mppi\"", "a string of 257 characters", "missing", ...
  std::string describe() const;
};

struct BadInput {
  std::string path;   // where the value goes: "ego.px", "obstacles[0].class", "obstacles"
  BadValue value;     // what is put there
  std::string field;  // the field the refusal must name
  // Why a transport cannot send this entry ("" : it is sent). Every entry is sent by at least
  // one transport.
  std::string not_http;
  std::string not_dds;
  // An entry HTTP cannot send as a JSON value may still have a text that would carry it (NaN,
  // Infinity, bytes that are not UTF-8): the JSON text put in the value's place, which the
  // service must refuse as a malformed body. "" : none.
  std::string http_raw;
  int http_status = 400;                      // 404 for a model the store does not hold
  std::string http_code = "invalid_request";  // the answer's error.code

  std::string describe() const { return path + " = " + value.describe(); }
};

// Every entry, in a fixed order.
const std::vector<BadInput>& badInputCorpus();

// The good request the bad values are put into: Scenario I (ego (0, 0.5, 0, 10), one obstacle
// (10, 0.5, 0, 1)) for NMPC, with u_prev and request_id set.
nlohmann::json goodRequestBody(const std::string& request_id);
// The body of one entry's request over HTTP (call only when not_http is empty).
std::string httpBody(const BadInput& entry, const std::string& request_id);
// The body with the entry's http_raw text in the value's place (call only when it has one).
std::string httpRawBody(const BadInput& entry, const std::string& request_id);
// The DDS message of one entry's request (call only when not_dds is empty): client_id
// "bad-input" unless the entry sets it.
msg::PlanRequestMsg ddsRequest(const BadInput& entry, const std::string& request_id);

// The PlanRequest_ members (idl/drcmpc.idl) an entry's DDS message sets: "ego.px",
// "obstacles[].state.px", "has_alpha", ... Each member must be set by some entry or be in
// ddsMembersWithoutBadValue().
std::vector<std::string> ddsMembers(const BadInput& entry);
// PlanRequest_ members of which every value is valid, with the reason.
const std::vector<std::pair<std::string, std::string>>& ddsMembersWithoutBadValue();

// The rules of core/planner/request_validation.cpp, one per `return ValidationError{` in it, in
// its order: a rule is hit when the refusal's field matches field_pattern (a regex) and its
// message contains message_part. The corpus must hit every one.
struct ValidationRule {
  std::string field_pattern;
  std::string message_part;
};
const std::vector<ValidationRule>& validationRules();

}  // namespace drcmpc::test
