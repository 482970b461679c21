#include "bad_input_corpus.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>

#include "service_requests.h"

namespace drcmpc::test {
namespace {

using nlohmann::json;
using Kind = BadValue::Kind;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Why a transport cannot send an entry.
const char* const kJsonHasNoNaN =
    "JSON has no NaN or Infinity: the literal is a syntax error and 1e999 overflows (both "
    "refused naming the body); a string (\"NaN\", \"Infinity\") is this field's wrong-type entry";
const char* const kDdsIsTyped = "the DDS type fixes each member's type";
const char* const kDdsHasEveryMember = "a DDS sample has every member";
const char* const kDdsHasEachMemberOnce = "a DDS struct has each member once";
const char* const kNotInIdl = "PlanRequest_ (idl/drcmpc.idl) has no y_ref and no goal";
const char* const kJsonEpsilonIsOneValue = "JSON's epsilon is one value, a number or \"model\"";
const char* const kJsonIsUtf8 =
    "a JSON text is UTF-8: bytes that are not are refused by the parser, naming the body";
const char* const kEmptyModelIsDefaultOverDds =
    "over DDS the empty model is the default model (idl/drcmpc.idl)";

// One PlanRequest_ field the corpus writes: the members it sets and how.
struct DdsField {
  std::vector<std::string> members;
  std::function<void(msg::PlanRequestMsg&, double)> number;
  std::function<void(msg::PlanRequestMsg&, const std::string&)> text;
};

const std::map<std::string, DdsField>& ddsFields() {
  using M = msg::PlanRequestMsg;
  static const std::map<std::string, DdsField> fields = {
      {"ego.px", {{"ego.px"}, [](M& m, double x) { m.ego().px(x); }, {}}},
      {"ego.py", {{"ego.py"}, [](M& m, double x) { m.ego().py(x); }, {}}},
      {"ego.theta", {{"ego.theta"}, [](M& m, double x) { m.ego().theta(x); }, {}}},
      {"ego.v", {{"ego.v"}, [](M& m, double x) { m.ego().v(x); }, {}}},
      {"u_prev.a", {{"u_prev.a"}, [](M& m, double x) { m.u_prev().a(x); }, {}}},
      {"u_prev.delta", {{"u_prev.delta"}, [](M& m, double x) { m.u_prev().delta(x); }, {}}},
      {"obstacles[0].px",
       {{"obstacles[].state.px"}, [](M& m, double x) { m.obstacles()[0].state().px(x); }, {}}},
      {"obstacles[0].py",
       {{"obstacles[].state.py"}, [](M& m, double x) { m.obstacles()[0].state().py(x); }, {}}},
      {"obstacles[0].theta",
       {{"obstacles[].state.theta"},
        [](M& m, double x) { m.obstacles()[0].state().theta(x); },
        {}}},
      {"obstacles[0].v",
       {{"obstacles[].state.v"}, [](M& m, double x) { m.obstacles()[0].state().v(x); }, {}}},
      {"v_ref",
       {{"has_v_ref", "v_ref"},
        [](M& m, double x) {
          m.has_v_ref(true);
          m.v_ref(x);
        },
        {}}},
      {"epsilon",
       {{"has_epsilon", "epsilon"},
        [](M& m, double x) {
          m.has_epsilon(true);
          m.epsilon(x);
        },
        {}}},
      {"alpha",
       {{"has_alpha", "alpha"},
        [](M& m, double x) {
          m.has_alpha(true);
          m.alpha(x);
        },
        {}}},
      {"d_safe",
       {{"has_d_safe", "d_safe"},
        [](M& m, double x) {
          m.has_d_safe(true);
          m.d_safe(x);
        },
        {}}},
      {"request_id", {{"request_id"}, {}, [](M& m, const std::string& s) { m.request_id(s); }}},
      {"planner", {{"planner"}, {}, [](M& m, const std::string& s) { m.planner(s); }}},
      {"model", {{"model"}, {}, [](M& m, const std::string& s) { m.model(s); }}},
      {"client_id", {{"client_id"}, {}, [](M& m, const std::string& s) { m.client_id(s); }}},
      {"obstacles[0].id",
       {{"obstacles[].id"}, {}, [](M& m, const std::string& s) { m.obstacles()[0].id(s); }}},
      {"obstacles[0].class",
       {{"obstacles[].obstacle_class"},
        {},
        [](M& m, const std::string& s) { m.obstacles()[0].obstacle_class(s); }}},
  };
  return fields;
}

bool inIdl(const std::string& path) {
  return ddsFields().count(path) || path == "obstacles" || path == "obstacles[1].id";
}

BadInput make(const std::string& path, BadValue v, const std::string& field) {
  BadInput e;
  e.path = path;
  e.value = std::move(v);
  e.field = field.empty() ? path : field;
  if (!inIdl(path)) e.not_dds = kNotInIdl;
  return e;
}

BadInput number(const std::string& path, double x, const std::string& field = "") {
  BadValue v;
  v.kind = Kind::Number;
  v.number = x;
  BadInput e = make(path, v, field);
  if (!std::isfinite(x)) {
    e.not_http = kJsonHasNoNaN;
    e.http_raw = std::isnan(x) ? "NaN" : x > 0 ? "Infinity" : "-Infinity";
  }
  return e;
}

BadInput text(const std::string& path, const std::string& s, const std::string& field = "") {
  BadValue v;
  v.kind = Kind::Text;
  v.text = s;
  return make(path, v, field);
}

BadInput wrongType(const std::string& path, const json& j, const std::string& field = "") {
  BadValue v;
  v.kind = Kind::Json;
  v.json_value = j;
  BadInput e = make(path, v, field);
  e.not_dds = kDdsIsTyped;
  return e;
}

BadInput missing(const std::string& path, const std::string& field = "") {
  BadValue v;
  v.kind = Kind::Missing;
  BadInput e = make(path, v, field);
  e.not_dds = kDdsHasEveryMember;
  return e;
}

// Bytes that are not UTF-8 in a string: over DDS a string is any bytes.
BadInput notUtf8(const std::string& path, const std::string& bytes = "car\xff\xc3") {
  BadInput e = text(path, bytes);
  e.not_http = kJsonIsUtf8;
  e.http_raw = "\"" + bytes + "\"";
  return e;
}

BadInput obstacles(std::size_t n) {
  BadValue v;
  v.kind = Kind::Obstacles;
  v.count = n;
  return make("obstacles", v, "obstacles");
}

BadInput unknownModel(const std::string& s, const std::string& code) {
  BadInput e = text("model", s);
  e.http_status = 404;
  e.http_code = code;
  return e;
}

// The corpus itself, field by field. Out-of-range values are the bounds of docs/api.md
// "Validation" crossed (config/planner.json's state and input bounds, RequestLimits).
std::vector<BadInput> build() {
  const std::string long_id(257, 'r');
  const std::string huge(100000, 'x');
  std::vector<BadInput> c;
  auto add = [&c](BadInput e) { c.push_back(std::move(e)); };
  auto nonFinite = [&](const std::string& path) {
    add(number(path, kNaN));
    add(number(path, kInf));
    add(number(path, -kInf));
  };
  // A number every request has: missing, of the wrong type, non-finite.
  auto requiredNumber = [&](const std::string& path) {
    add(missing(path));
    add(wrongType(path, "NaN"));
    add(wrongType(path, nullptr));
    nonFinite(path);
  };
  // An optional number: null is "absent" (valid), so only a string is of the wrong type.
  auto optionalNumber = [&](const std::string& path) {
    add(wrongType(path, "Infinity"));
    nonFinite(path);
  };

  // request_id: at most 256 characters.
  add(text("request_id", long_id));
  add(text("request_id", huge));
  add(wrongType("request_id", 7));
  add(notUtf8("request_id"));
  // planner: nmpc | cmpc | drcmpc (absent: nmpc).
  add(text("planner", "mppi"));
  add(text("planner", ""));
  add(text("planner", "NMPC"));
  add(text("planner", huge));
  add(notUtf8("planner"));
  add(wrongType("planner", 5));
  add(wrongType("planner", nullptr));
  // model: "name" or "name@version" of a stored model.
  add(unknownModel("nope", "unknown_model"));
  add(unknownModel("fixture@99", "unknown_version"));
  add(text("model", "../etc"));
  add(text("model", "fixture@two"));
  add(text("model", "fixture@0"));
  add(text("model", "fixture@"));
  add(text("model", std::string(65, 'm')));
  add(text("model", huge));
  add(notUtf8("model"));
  {
    BadInput empty = text("model", "");
    empty.not_dds = kEmptyModelIsDefaultOverDds;
    add(empty);
  }
  add(wrongType("model", 5));
  // client_id: 1 to 200 characters of [A-Za-z0-9_.:-].
  add(text("client_id", ""));
  add(text("client_id", "car'7"));
  add(text("client_id", "car 7"));
  add(text("client_id", "car/7"));
  add(text("client_id", std::string(201, 'c')));
  add(text("client_id", huge));
  add(notUtf8("client_id"));
  add(wrongType("client_id", 5));

  // ego: an object of four finite numbers within the state bounds, |px| <= 1e6.
  add(missing("ego"));
  add(wrongType("ego", json::array({0, 0.5, 0, 10})));
  add(wrongType("ego", nullptr));
  add(wrongType("ego.z", 1));  // an unknown field
  for (const char* k : {"ego.px", "ego.py", "ego.theta", "ego.v"}) requiredNumber(k);
  add(number("ego.px", 1e6 + 1));
  add(number("ego.px", -2e6));
  add(number("ego.px", 1e19));
  add(number("ego.py", -0.1));
  add(number("ego.py", 2.1));
  add(number("ego.py", 2e6));
  add(number("ego.theta", -0.1));
  add(number("ego.theta", 6.3));
  add(number("ego.theta", 13.0));  // |theta| > 4 pi
  add(number("ego.theta", -13.0));
  add(number("ego.v", -1.0));
  add(number("ego.v", 15.1));
  add(number("ego.v", 1e308));

  // u_prev: optional; when given, both inputs within the input bounds.
  add(wrongType("u_prev", json::array({0, 0})));
  add(wrongType("u_prev.jerk", 0));
  for (const char* k : {"u_prev.a", "u_prev.delta"}) requiredNumber(k);
  add(number("u_prev.a", -4.1));
  add(number("u_prev.a", 4.1));
  add(number("u_prev.delta", -0.6));
  add(number("u_prev.delta", 0.6));

  // obstacles: at most 16, each with a unique id, a known class and a state near the ego.
  add(obstacles(17));
  add(obstacles(10000));
  add(wrongType("obstacles", "none"));
  add(wrongType("obstacles", json::object()));
  add(wrongType("obstacles", nullptr));
  add(wrongType("obstacles[0]", 3));
  add(wrongType("obstacles[0].vx", 1));  // an unknown field
  add(missing("obstacles[0].id"));
  add(text("obstacles[0].id", ""));
  add(text("obstacles[0].id", std::string(65, 'i')));
  std::string accented;  // 65 characters, 130 bytes: the limit counts characters
  for (int k = 0; k < 65; ++k) accented += "\xc3\xa9";
  add(text("obstacles[0].id", accented));
  add(text("obstacles[0].id", huge));
  add(notUtf8("obstacles[0].id"));
  add(notUtf8("obstacles[0].id", "\xc0\xaf"));          // an overlong '/'
  add(notUtf8("obstacles[0].id", "car\xed\xa0\x80"));   // a surrogate
  add(notUtf8("obstacles[0].id", "\xf4\x90\x80\x80"));  // past U+10FFFF
  add(notUtf8("obstacles[0].id", "car\xe2\x82"));       // cut short
  add(wrongType("obstacles[0].id", true));
  add(wrongType("obstacles[0].id", 1.5));
  add(wrongType("obstacles[0].id", nullptr));
  {
    BadValue copy;
    copy.kind = Kind::CopyObstacle;
    add(make("obstacles[1].id", copy, "obstacles[1].id"));
  }
  add(text("obstacles[0].class", "truck"));
  add(text("obstacles[0].class", std::string(65, 'k')));
  add(text("obstacles[0].class", huge));
  add(notUtf8("obstacles[0].class"));
  add(wrongType("obstacles[0].class", 2));
  for (const char* k :
       {"obstacles[0].px", "obstacles[0].py", "obstacles[0].theta", "obstacles[0].v"})
    requiredNumber(k);
  add(number("obstacles[0].px", 1e4 + 1));  // more than 10 km from the ego (at px 0)
  add(number("obstacles[0].px", -1e4 - 1));
  add(number("obstacles[0].px", 1e19));
  add(number("obstacles[0].py", 1e4 + 1));
  add(number("obstacles[0].py", -1e4 - 1));
  add(number("obstacles[0].theta", 12.6));  // |theta| > 4 pi = 12.566
  add(number("obstacles[0].theta", -12.6));
  add(number("obstacles[0].theta", 1e300));
  add(number("obstacles[0].v", -2.0));
  add(number("obstacles[0].v", 100.5));
  add(number("obstacles[0].v", 1e300));

  // v_ref and y_ref: within the speed and py bounds.
  optionalNumber("v_ref");
  add(number("v_ref", -1.0));
  add(number("v_ref", 15.5));
  add(wrongType("y_ref", "0.5"));
  add(number("y_ref", -0.1));
  add(number("y_ref", 2.1));
  add(number("y_ref", 1e300));
  // goal: {px, py}, each finite within 1e6 m of the origin.
  add(wrongType("goal", json::array({400, 0.5})));
  add(wrongType("goal", "far"));
  add(wrongType("goal.pz", 0));  // an unknown field
  add(missing("goal.px"));
  add(wrongType("goal.px", "400"));
  add(wrongType("goal.py", nullptr));
  add(number("goal.px", 1e6 + 1));
  add(number("goal.px", -2e6));
  add(number("goal.py", 2e6));
  add(number("goal.py", 1e300));

  // epsilon: in [0, 1000], or "model".
  add(wrongType("epsilon", "big"));
  add(wrongType("epsilon", true));
  add(wrongType("epsilon", json::object()));
  nonFinite("epsilon");
  add(number("epsilon", -0.1));
  add(number("epsilon", -1e-300));
  add(number("epsilon", 1000.5));
  add(number("epsilon", 1e308));
  {
    BadValue both;
    both.kind = Kind::NumberAndModel;
    both.number = 0.1;
    BadInput e = make("epsilon", both, "epsilon");
    e.not_http = kJsonEpsilonIsOneValue;
    add(e);
  }
  // alpha: in [1e-9, 1).
  optionalNumber("alpha");
  add(number("alpha", 0.0));  // also a DDS writer that sets has_alpha and forgets the value
  add(number("alpha", -0.1));
  add(number("alpha", 1e-10));
  add(number("alpha", 1.0));
  add(number("alpha", 1.5));
  // d_safe: in (0, 1e4] m^2.
  optionalNumber("d_safe");
  add(number("d_safe", 0.0));  // also a DDS writer that sets has_d_safe and forgets the value
  add(number("d_safe", -1.0));
  add(number("d_safe", 1e4 + 1));
  add(number("d_safe", 1e300));

  // report_support: true or false only (over DDS a boolean, every value valid).
  add(wrongType("report_support", 1));
  add(wrongType("report_support", "true"));
  add(wrongType("report_support", nullptr));

  // The body's own structure.
  add(wrongType("egoo", 1));  // an unknown field
  {
    BadValue twice;
    twice.kind = Kind::DuplicateKey;
    twice.json_value = "cmpc";
    BadInput e = make("planner", twice, "planner");
    e.not_dds = kDdsHasEachMemberOnce;
    add(e);
  }
  return c;
}

// A path's segments: "obstacles[0].px" -> {"obstacles", 0}, {"px", -1}.
std::vector<std::pair<std::string, int>> segments(const std::string& path) {
  std::vector<std::pair<std::string, int>> out;
  std::size_t start = 0;
  while (start <= path.size()) {
    std::size_t dot = path.find('.', start);
    if (dot == std::string::npos) dot = path.size();
    std::string part = path.substr(start, dot - start);
    int index = -1;
    if (const auto open = part.find('['); open != std::string::npos) {
      index = std::stoi(part.substr(open + 1));
      part = part.substr(0, open);
    }
    out.emplace_back(part, index);
    start = dot + 1;
  }
  return out;
}

json obstacleJson(std::size_t k) {
  return {{"id", tag("o", static_cast<long long>(k))},
          {"px", 20.0 + static_cast<double>(k % 1000) * 0.5},
          {"py", 1.5},
          {"theta", 0.0},
          {"v", 1.0}};
}

}  // namespace

std::string BadValue::describe() const {
  char buf[64];
  switch (kind) {
    case Kind::Number:
      if (std::isnan(number)) return "NaN";
      if (std::isinf(number)) return number > 0 ? "Inf" : "-Inf";
      // The shortest form that reads back as the same double.
      for (int digits = 6; digits < 17; ++digits) {
        std::snprintf(buf, sizeof buf, "%.*g", digits, number);
        if (std::strtod(buf, nullptr) == number) return buf;
      }
      std::snprintf(buf, sizeof buf, "%.17g", number);
      return buf;
    case Kind::Text: {
      if (text.size() > 40) return "a string of " + std::to_string(text.size()) + " bytes";
      std::string out = "\"";  // bytes past ASCII as \xHH: the text need not be UTF-8
      for (unsigned char ch : text) {
        if (ch >= 0x20 && ch < 0x7f) {
          out += static_cast<char>(ch);
        } else {
          std::snprintf(buf, sizeof buf, "\\x%02x", ch);
          out += buf;
        }
      }
      return out + "\"";
    }
    case Kind::Json:
      return "JSON " + json_value.dump();
    case Kind::Missing:
      return "missing";
    case Kind::Obstacles:
      return std::to_string(count) + " obstacles";
    case Kind::CopyObstacle:
      return "a copy of obstacles[0]";
    case Kind::DuplicateKey:
      return "a second key of its name (" + json_value.dump() + ")";
    case Kind::NumberAndModel:
      return "has_epsilon with a number and epsilon_from_model";
  }
  return "?";
}

const std::vector<BadInput>& badInputCorpus() {
  static const std::vector<BadInput> corpus = build();
  return corpus;
}

json goodRequestBody(const std::string& request_id) {
  return {{"request_id", request_id},
          {"planner", "nmpc"},
          {"ego", {{"px", 0.0}, {"py", 0.5}, {"theta", 0.0}, {"v", 10.0}}},
          {"u_prev", {{"a", 0.0}, {"delta", 0.0}}},
          {"obstacles",
           json::array(
               {{{"id", "obstacle-1"}, {"px", 10.0}, {"py", 0.5}, {"theta", 0.0}, {"v", 1.0}}})}};
}

std::string httpBody(const BadInput& e, const std::string& request_id) {
  if (!e.not_http.empty()) throw std::logic_error(e.describe() + ": not sent over HTTP");
  json body = goodRequestBody(request_id);
  const BadValue& v = e.value;
  switch (v.kind) {
    case Kind::Obstacles:
      body["obstacles"] = json::array();
      for (std::size_t k = 0; k < v.count; ++k) body["obstacles"].push_back(obstacleJson(k));
      return body.dump();
    case Kind::CopyObstacle:
      body["obstacles"].push_back(body["obstacles"][0]);
      return body.dump();
    case Kind::DuplicateKey:
      // nlohmann::json holds each key once: write the second one into the text.
      return "{" + json(e.path).dump() + ":" + v.json_value.dump() + "," + body.dump().substr(1);
    default:
      break;
  }
  const auto parts = segments(e.path);
  if (parts.front().first == "goal" && parts.size() > 1)
    body["goal"] = {{"px", 400.0}, {"py", 0.5}};
  json* parent = &body;
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
    parent = &(*parent)[parts[k].first];
    if (parts[k].second >= 0) parent = &(*parent)[static_cast<std::size_t>(parts[k].second)];
  }
  const auto& [key, index] = parts.back();
  json* slot = &(*parent)[key];
  if (index >= 0) slot = &(*slot)[static_cast<std::size_t>(index)];
  switch (v.kind) {
    case Kind::Number:
      *slot = v.number;
      break;
    case Kind::Text:
      *slot = v.text;
      break;
    case Kind::Json:
      *slot = v.json_value;
      break;
    case Kind::Missing:
      if (index >= 0) throw std::logic_error(e.describe() + ": cannot remove an array element");
      parent->erase(key);
      break;
    default:
      throw std::logic_error(e.describe() + ": not a JSON value");
  }
  return body.dump(-1, ' ', false, json::error_handler_t::strict);
}

std::string httpRawBody(const BadInput& e, const std::string& request_id) {
  if (e.http_raw.empty()) throw std::logic_error(e.describe() + ": has no raw JSON text");
  // The entry's path with a placeholder string, then the placeholder's JSON replaced.
  BadInput placeholder = e;
  placeholder.not_http.clear();
  placeholder.value.kind = Kind::Text;
  placeholder.value.text = "@bad-input-placeholder@";
  std::string body = httpBody(placeholder, request_id);
  const std::string quoted = json(placeholder.value.text).dump();
  return body.replace(body.find(quoted), quoted.size(), e.http_raw);
}

msg::PlanRequestMsg ddsRequest(const BadInput& e, const std::string& request_id) {
  if (!e.not_dds.empty()) throw std::logic_error(e.describe() + ": not sent over DDS");
  msg::PlanRequestMsg m;
  m.client_id("bad-input");
  m.request_id(request_id);
  m.planner("nmpc");
  m.ego().px(0.0);
  m.ego().py(0.5);
  m.ego().theta(0.0);
  m.ego().v(10.0);
  msg::ObstacleMsg o;
  o.id("obstacle-1");
  o.state().px(10.0);
  o.state().py(0.5);
  o.state().theta(0.0);
  o.state().v(1.0);
  m.obstacles().push_back(o);
  const BadValue& v = e.value;
  switch (v.kind) {
    case Kind::Obstacles:
      m.obstacles().clear();
      for (std::size_t k = 0; k < v.count; ++k) {
        const json j = obstacleJson(k);
        o.id(j["id"].get<std::string>());
        o.state().px(j["px"].get<double>());
        o.state().py(j["py"].get<double>());
        m.obstacles().push_back(o);
      }
      return m;
    case Kind::CopyObstacle:
      m.obstacles().push_back(m.obstacles()[0]);
      return m;
    case Kind::NumberAndModel:
      m.has_epsilon(true);
      m.epsilon(v.number);
      m.epsilon_from_model(true);
      return m;
    case Kind::Number:
      ddsFields().at(e.path).number(m, v.number);
      return m;
    case Kind::Text:
      ddsFields().at(e.path).text(m, v.text);
      return m;
    default:
      throw std::logic_error(e.describe() + ": not a DDS value");
  }
}

std::vector<std::string> ddsMembers(const BadInput& e) {
  switch (e.value.kind) {
    case Kind::Obstacles:
      return {"obstacles"};
    case Kind::CopyObstacle:
      return {"obstacles", "obstacles[].id"};
    case Kind::NumberAndModel:
      return {"has_epsilon", "epsilon", "epsilon_from_model"};
    default:
      return ddsFields().at(e.path).members;
  }
}

const std::vector<std::pair<std::string, std::string>>& ddsMembersWithoutBadValue() {
  static const std::vector<std::pair<std::string, std::string>> members = {
      {"report_support", "a boolean: true and false are both valid"},
  };
  return members;
}

const std::vector<ValidationRule>& validationRules() {
  static const std::vector<ValidationRule> rules = {
      {R"(request_id)", "is not UTF-8 text"},
      {R"(request_id)", "is longer than"},
      {R"(ego\.(px|py|theta|v))", "must be a finite number"},
      {R"(ego\.(px|py))", "beyond the bound"},
      {R"(ego\.(px|py|theta|v))", "outside the state bounds"},
      {R"(u_prev\.(a|delta))", "must be a finite number"},
      {R"(u_prev\.(a|delta))", "outside the input bounds"},
      {R"(obstacles)", "are allowed"},
      {R"(obstacles\[\d+\]\.id)", "must not be empty"},
      {R"(obstacles\[\d+\]\.id)", "is not UTF-8 text"},
      {R"(obstacles\[\d+\]\.id)", "is longer than"},
      {R"(obstacles\[\d+\]\.id)", "is not unique"},
      {R"(obstacles\[\d+\]\.(px|py|theta|v))", "must be a finite number"},
      {R"(obstacles\[\d+\]\.(px|py))", "from the ego's"},
      {R"(obstacles\[\d+\]\.theta)", "within [-4 pi, 4 pi]"},
      {R"(obstacles\[\d+\]\.v)", "must be >= 0"},
      {R"(obstacles\[\d+\]\.class)", "is not a declared class"},
      {R"(obstacles\[\d+\]\.v)", "above the limit"},
      {R"(v_ref)", "must be a finite speed"},
      {R"(y_ref)", "must be a finite lateral position"},
      {R"(goal\.(px|py))", "must be a finite number within"},
      {R"(d_safe)", "must be a number in (0, "},
      {R"(alpha)", "must be in ["},
      {R"(epsilon)", "is both a number and \"model\""},
      {R"(epsilon)", "must be a number in [0, "},
  };
  return rules;
}

}  // namespace drcmpc::test
