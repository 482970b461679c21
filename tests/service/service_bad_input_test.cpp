// The bad-input corpus (tests/service/bad_input_corpus.h) against the real service: every entry
// over HTTP (a JSON body) and over DDS (a PlanRequest_ sample; NaN and Inf travel as they are),
// one service process per transport. Each must be refused naming the field, with an answer of
// bounded size (a 100,000-character value is not echoed whole), and the good request sent after
// it must be solved: the service's planner has a 60 s solve limit instead of the 0.5 s
// deadline, so "solved" does not depend on the machine's load. Each good plan passes the
// independent oracle (service_oracle.h). Nothing refused is logged.
// BadInputCorpus.* checks the corpus itself against the request's definitions: every field of
// service/openapi.json's PlanRequest, every member of idl/drcmpc.idl's PlanRequest_ and every
// rule of core/planner/request_validation.cpp has an entry.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "bad_input_corpus.h"
#include "core/planner/request_validation.h"
#include "io/json_field_error.h"
#include "io/planner_config_json.h"
#include "io/wire_json.h"
#include "service_oracle.h"
#include "service_process.h"
#include "service_requests.h"
#include "wire/dds_convert.h"
#include "wire/dds_participant.h"

using nlohmann::json;
namespace t = drcmpc::test;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  if (!in) throw std::runtime_error("cannot read " + path);
  return s.str();
}

// The longest answer to a refusal: its message names the field and may quote the start of the
// value, never the whole of a 100,000-character one.
constexpr std::size_t kMaxRefusalBytes = 512;

// A refused request's id as the answer echoes it (service/plan_gateway.cpp: cut to 256
// characters and "...").
std::string echoedId(const std::string& id) {
  return id.size() <= drcmpc::RequestLimits::kMaxRequestIdLength
             ? id
             : id.substr(0, drcmpc::RequestLimits::kMaxRequestIdLength) + "...";
}

// config/planner.json with a solve limit of 60 s (its own 0.5 s is a wall-clock deadline that a
// loaded machine can hit), in a folder of its own.
class LongSolveLimit {
 public:
  LongSolveLimit() {
    char tmpl[] = "/tmp/drcmpc-bad-input-XXXXXX";
    if (!::mkdtemp(tmpl)) throw std::runtime_error("mkdtemp failed");
    dir_ = tmpl;
    json c = json::parse(readText(t::sourceDir() + "/config/planner.json"));
    c["solver"]["max_cpu_time"] = 60.0;
    std::ofstream(path()) << c.dump(2);
  }
  ~LongSolveLimit() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string path() const { return dir_ + "/planner.json"; }
  t::ServiceOptions options(bool dds) const {
    t::ServiceOptions o;
    o.dds = dds;
    o.extra = {{"planner_config", path()}};
    return o;
  }

 private:
  std::string dir_;
};

// The k-th good request: the three planners in turn, every fifth without obstacles, every other
// one's obstacle id of 2-, 3- and 4-byte UTF-8 characters (valid text, which the UTF-8 rule must
// let through). DRCMPC asks for the support report, which the oracle needs for the reachable
// cells.
json goodBody(int k) {
  json b = t::goodRequestBody(t::tag("good-", k));
  static const char* const planners[] = {"nmpc", "cmpc", "drcmpc"};
  b["planner"] = planners[k % 3];
  if (k % 3 == 2) b["report_support"] = true;
  if (k % 2 == 1) b["obstacles"][0]["id"] = "car-\xc3\xbc-\xe8\xbb\x8a-\xf0\x9f\x9a\x97";
  if (k % 5 == 4) b["obstacles"] = json::array();
  return b;
}

std::string postPlan(const std::string& body) {
  return "POST /v1/plan HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\nContent-Type: "
         "application/json\r\nContent-Length: " +
         std::to_string(body.size()) + "\r\n\r\n" + body;
}

// A plan answer for Scenario I's ego: solved, the horizon's states from the requested state,
// every input within config/planner.json's input bounds.
void expectSolvedPlan(const std::string& status, const std::vector<std::array<double, 4>>& states,
                      const std::vector<std::array<double, 2>>& controls, const std::string& what) {
  EXPECT_EQ(status, "solved") << what;
  ASSERT_EQ(states.size(), 9u) << what;
  ASSERT_EQ(controls.size(), 8u) << what;
  EXPECT_EQ(states[0], (std::array<double, 4>{0.0, 0.5, 0.0, 10.0})) << what;
  for (const auto& u : controls) {
    EXPECT_LE(std::abs(u[0]), 4.0 + 1e-6) << what;
    EXPECT_LE(std::abs(u[1]), 0.5 + 1e-6) << what;
  }
}

// Prints how many entries a transport sent and why it did not send the others.
void printTally(const char* transport, std::size_t sent, std::size_t longest,
                const std::map<std::string, std::vector<std::string>>& not_sent) {
  std::size_t skipped = 0;
  for (const auto& [reason, entries] : not_sent) skipped += entries.size();
  std::printf(
      "%s: %zu bad-input entries sent (the longest refusal %zu bytes), %zu not "
      "expressible:\n",
      transport, sent, longest, skipped);
  for (const auto& [reason, entries] : not_sent) {
    std::printf("  %zu because %s:", entries.size(), reason.c_str());
    for (const std::string& e : entries) std::printf(" [%s]", e.c_str());
    std::printf("\n");
  }
}

// ---- The corpus against the request's definitions (no service) ----

// Every field path of service/openapi.json's PlanRequest: "ego", "ego.px", "obstacles",
// "obstacles[0]", "obstacles[0].id", ...
void schemaFields(const json& doc, const json& schema, const std::string& path,
                  std::set<std::string>& out) {
  const json* s = &schema;
  if (s->contains("$ref")) {
    const std::string ref = (*s)["$ref"];
    s = &doc["components"]["schemas"][ref.substr(ref.rfind('/') + 1)];
  }
  if (s->contains("allOf"))
    for (const json& part : (*s)["allOf"]) schemaFields(doc, part, path, out);
  if (s->contains("properties"))
    for (const auto& [key, sub] : (*s)["properties"].items()) {
      const std::string p = path.empty() ? key : path + "." + key;
      out.insert(p);
      schemaFields(doc, sub, p, out);
    }
  if (s->contains("items")) {
    out.insert(path + "[0]");
    schemaFields(doc, (*s)["items"], path + "[0]", out);
  }
}

// Every member path of idl/drcmpc.idl's PlanRequest_: "ego.px", "obstacles",
// "obstacles[].state.px", "has_alpha", ...
std::set<std::string> idlMembers() {
  std::string idl = readText(t::sourceDir() + "/idl/drcmpc.idl");
  idl = std::regex_replace(idl, std::regex("//[^\n]*"), "");
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> structs;
  const std::regex struct_re(R"(struct\s+(\w+)\s*\{([^}]*)\})");
  const std::regex member_re(R"(([\w<>:]+)\s+(\w+)\s*;)");
  for (std::sregex_iterator it(idl.begin(), idl.end(), struct_re), end; it != end; ++it) {
    const std::string body = (*it)[2];
    auto& members = structs[(*it)[1]];
    for (std::sregex_iterator m(body.begin(), body.end(), member_re); m != end; ++m)
      members.emplace_back((*m)[1], (*m)[2]);
  }
  std::set<std::string> out;
  std::function<void(const std::string&, const std::string&)> expand =
      [&](const std::string& type, const std::string& prefix) {
        for (const auto& [member_type, name] : structs.at(type)) {
          const std::string p = prefix + name;
          std::smatch seq;
          if (structs.count(member_type)) {
            expand(member_type, p + ".");
          } else if (std::regex_match(member_type, seq, std::regex(R"(sequence<(\w+)>)")) &&
                     structs.count(seq[1])) {
            out.insert(p);
            expand(seq[1], p + "[].");
          } else {
            out.insert(p);
          }
        }
      };
  expand("PlanRequest_", "");
  return out;
}

// The index of the rule a validation error comes from, or -1.
int ruleOf(const drcmpc::ValidationError& error) {
  const auto& rules = t::validationRules();
  for (std::size_t k = 0; k < rules.size(); ++k)
    if (std::regex_match(error.field, std::regex(rules[k].field_pattern)) &&
        error.message.find(rules[k].message_part) != std::string::npos)
      return static_cast<int>(k);
  return -1;
}

}  // namespace

TEST(BadInputCorpus, EveryEntryIsSentByATransportThatCanExpressIt) {
  const auto& corpus = t::badInputCorpus();
  ASSERT_GE(corpus.size(), 150u);
  for (const t::BadInput& e : corpus) {
    EXPECT_TRUE(e.not_http.empty() || e.not_dds.empty()) << e.describe() << ": sent by neither";
    if (e.not_http.empty()) {
      std::string body;
      ASSERT_NO_THROW(body = t::httpBody(e, "x")) << e.describe();
      // What is put into the JSON is there: a value of the given kind, not a silent no-op.
      EXPECT_NE(body, t::goodRequestBody("x").dump()) << e.describe();
    }
    if (e.not_dds.empty()) {
      EXPECT_NO_THROW(t::ddsRequest(e, "x")) << e.describe();
    }
  }
}

TEST(BadInputCorpus, CoversEveryFieldOfTheOpenApiPlanRequest) {
  const json doc = json::parse(readText(t::sourceDir() + "/service/openapi.json"));
  std::set<std::string> fields;
  schemaFields(doc, doc["components"]["schemas"]["PlanRequest"], "", fields);
  ASSERT_GE(fields.size(), 25u);  // the walk found the nested objects
  std::set<std::string> covered;
  for (const t::BadInput& e : t::badInputCorpus())
    if (e.not_http.empty()) covered.insert(e.path);
  for (const std::string& f : fields) EXPECT_TRUE(covered.count(f)) << f << ": no HTTP entry";
}

TEST(BadInputCorpus, CoversEveryMemberOfTheDdsPlanRequest) {
  const std::set<std::string> members = idlMembers();
  ASSERT_GE(members.size(), 25u);
  std::set<std::string> covered;
  for (const t::BadInput& e : t::badInputCorpus())
    if (e.not_dds.empty())
      for (const std::string& m : t::ddsMembers(e)) covered.insert(m);
  for (const auto& [member, reason] : t::ddsMembersWithoutBadValue()) covered.insert(member);
  for (const std::string& m : members) EXPECT_TRUE(covered.count(m)) << m << ": no DDS entry";
  for (const std::string& m : covered) EXPECT_TRUE(members.count(m)) << m << ": not in the IDL";
}

// Each rule is hit by the request a transport delivers to validation: the JSON reader's request
// over HTTP, the converted sample over DDS. The rule table has one row per rule of the source,
// so a new rule without a corpus entry fails here.
TEST(BadInputCorpus, HitsEveryRuleOfRequestValidation) {
  const std::string source = readText(t::sourceDir() + "/core/planner/request_validation.cpp");
  std::size_t sites = 0;
  for (std::size_t at = source.find("return ValidationError{"); at != std::string::npos;
       at = source.find("return ValidationError{", at + 1))
    ++sites;
  ASSERT_EQ(sites, t::validationRules().size())
      << "core/planner/request_validation.cpp has a rule the corpus's table does not list";
  const drcmpc::PlannerConfig config =
      drcmpc::loadPlannerConfigFile(t::sourceDir() + "/config/planner.json");
  std::vector<std::vector<std::string>> hits(sites);
  auto check = [&](const t::BadInput& e, const drcmpc::PlanRequest& r, const char* transport) {
    const auto error = drcmpc::validateRequest(r, config);
    if (!error) return;  // refused elsewhere (the planner name, the model, the client id)
    EXPECT_EQ(error->field, e.field) << transport << " " << e.describe() << ": " << error->message;
    const int rule = ruleOf(*error);
    ASSERT_GE(rule, 0) << error->field << ": " << error->message << " matches no rule";
    hits[static_cast<std::size_t>(rule)].push_back(std::string(transport) + " " + e.describe());
  };
  for (const t::BadInput& e : t::badInputCorpus()) {
    if (e.not_http.empty()) {
      try {
        check(e, drcmpc::wireRequestFromJson(json::parse(t::httpBody(e, "x"))).request, "HTTP");
      } catch (const drcmpc::FieldError&) {  // the reader refused it: no validation rule
      } catch (const json::exception&) {     // a key given twice: the service's parser's
      }
    }
    if (e.not_dds.empty()) check(e, drcmpc::dds::fromMsg(t::ddsRequest(e, "x")).request, "DDS");
  }
  for (std::size_t k = 0; k < sites; ++k)
    EXPECT_FALSE(hits[k].empty()) << "no entry hits rule " << k << " ("
                                  << t::validationRules()[k].field_pattern << ": "
                                  << t::validationRules()[k].message_part << ")";
}

// ---- The corpus against the service ----

TEST(BadInput, OverHttpEachIsRefusedNamingTheFieldAndTheNextPlanIsSolved) {
  LongSolveLimit limit;
  t::ServiceProcess svc(limit.options(false));
  svc.start();
  t::ServiceOracle oracle(svc);
  std::size_t sent = 0, raw_sent = 0, longest = 0;
  int good = 0;
  std::map<std::string, std::vector<std::string>> not_sent;
  for (const t::BadInput& e : t::badInputCorpus()) {
    if (!e.not_http.empty()) {
      not_sent[e.not_http].push_back(e.describe());
      if (!e.http_raw.empty()) {
        // What a client could write instead is a malformed body, refused as one.
        ++raw_sent;
        const t::RawReply r = t::rawHttp(svc.port(), postPlan(t::httpRawBody(e, "raw")));
        EXPECT_EQ(r.status, 400) << "HTTP raw " << e.http_raw << ": " << r.body.substr(0, 300);
        EXPECT_EQ(json::parse(r.body)["error"]["field"], "body") << r.body.substr(0, 300);
      }
      continue;
    }
    ++sent;
    const std::string what = "HTTP " + e.describe();
    const t::RawReply r = t::rawHttp(svc.port(), postPlan(t::httpBody(e, t::tag("bad-", sent))));
    EXPECT_EQ(r.status, e.http_status) << what << ": " << r.body.substr(0, 300);
    EXPECT_LE(r.body.size(), kMaxRefusalBytes) << what << ": " << r.body.substr(0, 300);
    longest = std::max(longest, r.body.size());
    json body;
    ASSERT_NO_THROW(body = json::parse(r.body)) << what << ": " << r.body.substr(0, 300);
    ASSERT_TRUE(body.contains("error")) << what << ": " << r.body.substr(0, 300);
    EXPECT_EQ(body["error"]["field"], e.field) << what << ": " << body.dump();
    EXPECT_FALSE(body["error"]["message"].get<std::string>().empty()) << what;
    EXPECT_EQ(body["error"]["code"], e.http_code) << what;

    const json g = goodBody(good++);
    const t::RawReply ok = t::rawHttp(svc.port(), postPlan(g.dump()), 120s);
    ASSERT_EQ(ok.status, 200) << "after " << what << ": " << ok.body.substr(0, 300);
    const json p = json::parse(ok.body);
    EXPECT_EQ(p["request_id"], g["request_id"]);
    std::vector<std::array<double, 4>> states;
    std::vector<std::array<double, 2>> controls;
    for (const json& x : p["states"]) states.push_back(x.get<std::array<double, 4>>());
    for (const json& u : p["controls"]) controls.push_back(u.get<std::array<double, 2>>());
    expectSolvedPlan(p["status"], states, controls,
                     "the " + g["planner"].get<std::string>() + " plan after " + what);
    oracle.expectAccepts(g, p, " after " + what);
  }
  printTally("HTTP", sent, longest, not_sent);
  std::printf(
      "HTTP: %zu of those sent as the raw JSON text that would carry them, each refused "
      "as a malformed body\n",
      raw_sent);
  EXPECT_GE(sent, 120u);
  EXPECT_EQ(oracle.checked(), good);  // every good plan solved and checked
  // Only the good plans were logged: a refusal changes nothing.
  const auto lines = t::readLogLines(svc.logDir());
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(good));
  for (std::size_t k = 0; k < lines.size(); ++k)
    EXPECT_EQ(lines[k]["response"]["request_id"], t::tag("good-", static_cast<long long>(k)));
  EXPECT_EQ(svc.stop(), 0);
}

TEST(BadInput, OverDdsEachIsAnsweredInvalidNamingTheFieldAndTheNextPlanIsSolved) {
  using namespace eprosima::fastdds::dds;
  LongSolveLimit limit;
  t::ServiceProcess svc(limit.options(true));
  svc.start();
  t::ServiceOracle oracle(svc);
  // A raw participant: DdsPlanClient refuses a bad client id before sending and filters
  // responses on its own; this one sends any sample and reads every response.
  drcmpc::dds::Participant p(svc.domain(), t::loopbackProfile());
  DataWriter* requests =
      p.publisher()->create_datawriter(p.requestTopic(), drcmpc::dds::Participant::planWriterQos());
  DataReader* responses = p.subscriber()->create_datareader(
      p.responseTopic(), drcmpc::dds::Participant::planReaderQos());
  ASSERT_NE(requests, nullptr);
  ASSERT_NE(responses, nullptr);
  // The plan topics are volatile: a request written before the service's reader (or a response
  // before this reader) matched would be lost. Wait for both matches.
  const auto until = std::chrono::steady_clock::now() + 30s;
  PublicationMatchedStatus to_service;
  SubscriptionMatchedStatus from_service;
  while (std::chrono::steady_clock::now() < until &&
         (to_service.current_count == 0 || from_service.current_count == 0)) {
    requests->get_publication_matched_status(to_service);
    responses->get_subscription_matched_status(from_service);
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_GT(to_service.current_count, 0);
  ASSERT_GT(from_service.current_count, 0);

  auto exchange =
      [&](drcmpc::msg::PlanRequestMsg& m) -> std::optional<drcmpc::msg::PlanResponseMsg> {
    if (!requests->write(&m)) return std::nullopt;
    const std::string id = echoedId(m.request_id());
    const auto deadline = std::chrono::steady_clock::now() + 120s;
    drcmpc::msg::PlanResponseMsg r;
    SampleInfo info;
    while (std::chrono::steady_clock::now() < deadline) {
      while (responses->take_next_sample(&r, &info) ==
             eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
        if (info.valid_data && r.request_id() == id) return r;
      responses->wait_for_unread_message(eprosima::fastrtps::Duration_t(1, 0));
    }
    return std::nullopt;
  };

  std::size_t sent = 0, longest = 0;
  int good = 0;
  std::map<std::string, std::vector<std::string>> not_sent;
  for (const t::BadInput& e : t::badInputCorpus()) {
    if (!e.not_dds.empty()) {
      not_sent[e.not_dds].push_back(e.describe());
      continue;
    }
    ++sent;
    const std::string what = "DDS " + e.describe();
    drcmpc::msg::PlanRequestMsg bad = t::ddsRequest(e, t::tag("bad-", sent));
    const auto r = exchange(bad);
    ASSERT_TRUE(r.has_value()) << what << ": no answer";
    EXPECT_EQ(r->status(), "invalid") << what << ": " << r->message();
    EXPECT_EQ(r->field(), e.field) << what << ": " << r->message();
    EXPECT_FALSE(r->message().empty()) << what;
    longest = std::max(longest, r->message().size());
    EXPECT_LE(r->message().size(), kMaxRefusalBytes) << what << ": " << r->message().substr(0, 300);
    // The planner name is echoed cut to its limit and "..." (service/plan_gateway.cpp).
    EXPECT_LE(r->planner().size(), drcmpc::RequestLimits::kMaxPlannerNameLength + 3) << what;
    EXPECT_TRUE(r->states().empty() && r->controls().empty()) << what;

    // The good request: the wire form of the HTTP test's; every fourth with its optional
    // numbers' flags cleared and NaN as their values (a cleared flag hides the value).
    const int k = good++;
    drcmpc::msg::PlanRequestMsg ok =
        drcmpc::dds::toMsg(drcmpc::wireRequestFromJson(goodBody(k)).request, "bad-input", "");
    if (k % 4 == 3) {
      const double nan = std::nan("");
      ok.v_ref(nan);
      ok.epsilon(nan);
      ok.alpha(nan);
      ok.d_safe(nan);
    }
    const auto plan = exchange(ok);
    ASSERT_TRUE(plan.has_value()) << "after " << what << ": no answer";
    std::vector<std::array<double, 4>> states;
    std::vector<std::array<double, 2>> controls;
    for (const auto& x : plan->states()) states.push_back({x.px(), x.py(), x.theta(), x.v()});
    for (const auto& u : plan->controls()) controls.push_back({u.a(), u.delta()});
    expectSolvedPlan(plan->status(), states, controls,
                     "the " + ok.planner() + " plan after " + what + " (" + plan->message() + ")");
    // The request as the service reads the sample (a cleared flag: the configuration's value).
    oracle.expectAccepts(drcmpc::dds::fromMsg(ok).request, *plan, " after " + what);
  }
  printTally("DDS", sent, longest, not_sent);
  EXPECT_GE(sent, 100u);
  EXPECT_EQ(oracle.checked(), good);  // every good plan solved and checked
  const auto lines = t::readLogLines(svc.logDir());
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(good));
  for (const json& line : lines) EXPECT_EQ(line["source"], "dds");
  EXPECT_EQ(svc.stop(), 0);
}
