// A second DDS vendor against the real service: drcmpc-cyclone-client (C, Eclipse Cyclone DDS,
// types from idl/drcmpc.idl by Cyclone's idlc) talks to drcmpc-service (Fast DDS) on loopback,
// each participant in its own process and configured for unicast to 127.0.0.1 only
// (config/dds/cyclonedds-loopback.xml, config/dds/loopback.xml). It finds the topics by their
// ROS 2 names and types, gets the same plan as the Fast DDS client, reads the active model as a
// late subscriber, and gets `invalid` naming the field for malformed requests.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "clients/dds_plan_client.h"
#include "clients/http_client.h"
#include "io/wire_json.h"
#include "service_oracle.h"
#include "service_process.h"
#include "service_requests.h"

using drcmpc::clients::DdsPlanClient;
using drcmpc::clients::HttpClient;
using nlohmann::json;
namespace t = drcmpc::test;
using namespace std::chrono_literals;

namespace {

const std::string kFastDdsProfile = t::loopbackProfile();
const std::string kCycloneConfig = DRCMPC_SOURCE_DIR "/config/dds/cyclonedds-loopback.xml";

// Runs drcmpc-cyclone-client MODE with the loopback configuration on the service's domain.
int cyclone(const t::ServiceProcess& svc, const std::string& mode,
            const std::vector<std::string>& args, std::string* out) {
  std::vector<std::string> argv = {DRCMPC_CYCLONE_CLIENT_BIN, mode, kCycloneConfig,
                                   std::to_string(svc.domain()), "30"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::string err;
  const int rc = t::runCommand(argv, out, &err);
  if (rc != 0) *out += "\n[stderr] " + err;
  return rc;
}

std::vector<json> jsonLines(const std::string& text) {
  std::vector<json> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] == '{') lines.push_back(json::parse(line));
  return lines;
}

json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

// The Fast DDS sample in the shape drcmpc-cyclone-client prints: every IDL field by its name.
json rawJson(const drcmpc::msg::PlanResponseMsg& m) {
  auto rows = [](const auto& table) {
    json out = json::array();
    for (const auto& row : table) {
      json values = json::array();
      for (double v : row.values()) values.push_back(number(v));
      out.push_back({{"values", values}});
    }
    return out;
  };
  json j = {{"client_id", m.client_id()},
            {"request_id", m.request_id()},
            {"status", m.status()},
            {"message", m.message()},
            {"field", m.field()},
            {"planner", m.planner()},
            {"model_name", m.model_name()},
            {"model_version", m.model_version()},
            {"controls", json::array()},
            {"states", json::array()},
            {"obstacles", json::array()},
            {"risk", rows(m.risk())},
            {"epsilon", json::array()},
            {"epsilon_effective", rows(m.epsilon_effective())},
            {"iterations", m.iterations()},
            {"solve_ms", number(m.solve_ms())},
            {"cost", number(m.cost())},
            {"max_slack", number(m.max_slack())},
            {"solver_status", m.solver_status()},
            {"warm_started", m.warm_started()},
            {"attempts", json::array()},
            {"dr_support", m.dr_support()},
            {"dr_support_margin", rows(m.dr_support_margin())},
            {"fallback_cause", m.fallback_cause()},
            {"support", json::array()},
            {"saturation_radius", rows(m.saturation_radius())},
            {"distance_to_distributions", rows(m.distance_to_distributions())},
            {"dr_centre", m.dr_centre()},
            {"dr_kernel_length", number(m.dr_kernel_length())}};
  for (const auto& u : m.controls()) j["controls"].push_back({{"a", u.a()}, {"delta", u.delta()}});
  for (const auto& x : m.states())
    j["states"].push_back({{"px", x.px()}, {"py", x.py()}, {"theta", x.theta()}, {"v", x.v()}});
  auto points = [](const auto& ps) {
    json out = json::array();
    for (const auto& p : ps) out.push_back({{"x", p.x()}, {"y", p.y()}});
    return out;
  };
  for (const auto& o : m.obstacles())
    j["obstacles"].push_back(
        {{"id", o.id()}, {"predictor", o.predictor()}, {"predicted", points(o.predicted())}});
  for (const auto& s : m.support()) {
    json weights = json::array();
    for (double w : s.weights()) weights.push_back(number(w));
    j["support"].push_back({{"obstacle", s.obstacle()},
                            {"step", s.step()},
                            {"samples", points(s.samples())},
                            {"weights", weights},
                            {"has_box", s.has_box()},
                            {"box_lo", {{"x", s.box_lo().x()}, {"y", s.box_lo().y()}}},
                            {"box_hi", {{"x", s.box_hi().x()}, {"y", s.box_hi().y()}}},
                            {"cells", points(s.cells())}});
  }
  for (double e : m.epsilon()) j["epsilon"].push_back(number(e));
  for (const auto& a : m.attempts())
    j["attempts"].push_back({{"kind", a.kind()},
                             {"status", a.status()},
                             {"iterations", a.iterations()},
                             {"ms", number(a.ms())},
                             {"evaluation_errors", a.evaluation_errors()}});
  return j;
}

// Wall times differ between two solves of the same problem; everything else must not.
bool isTiming(const std::string& pointer) {
  return pointer == "/solve_ms" || (pointer.rfind("/attempts/", 0) == 0 && pointer.size() > 3 &&
                                    pointer.compare(pointer.size() - 3, 3, "/ms") == 0);
}

// DRCMPC asks for the support too, so that it travels both ways (report_support out, the
// per-step support back).
drcmpc::PlanRequest scenarioOne(const std::string& planner, const std::string& request_id) {
  drcmpc::PlanRequest r =
      drcmpc::wireRequestFromJson(t::scenarioOneBody(planner, request_id)).request;
  r.report_support = planner == "drcmpc";
  return r;
}

json planCyclone(const t::ServiceProcess& svc, const std::string& request_id,
                 const std::string& planner, double ego_v) {
  std::string out;
  char v[32];
  std::snprintf(v, sizeof v, "%.17g", ego_v);
  const int rc =
      cyclone(svc, "plan",
              {"cyclone-client", request_id, planner, v, planner == "drcmpc" ? "1" : "0"}, &out);
  if (rc != 0) ADD_FAILURE() << "drcmpc-cyclone-client plan exited " << rc << ": " << out;
  const auto lines = jsonLines(out);
  return lines.empty() ? json::object() : lines.front();
}

}  // namespace

TEST(Cyclone, DiscoversTheServiceTopicsByTheirRos2NamesAndTypes) {
  auto svc = t::startWithDds();
  std::string out;
  ASSERT_EQ(cyclone(*svc, "discover", {}, &out), 0) << out << svc->stderrText();
  struct Expected {
    const char* kind;
    const char* topic;
    const char* type;
    const char* durability;
  };
  const Expected expected[] = {
      {"subscription", "rt/drcmpc/plan_request", "drcmpc_msgs::msg::dds_::PlanRequest_",
       "volatile"},
      {"publication", "rt/drcmpc/plan_response", "drcmpc_msgs::msg::dds_::PlanResponse_",
       "volatile"},
      {"publication", "rt/drcmpc/model_events", "drcmpc_msgs::msg::dds_::ModelEvent_",
       "transient_local"},
  };
  const auto endpoints = jsonLines(out);
  for (const Expected& e : expected) {
    bool found = false;
    for (const json& ep : endpoints)
      if (ep["kind"] == e.kind && ep["topic"] == e.topic) {
        found = true;
        EXPECT_EQ(ep["type"], e.type) << e.topic;
        EXPECT_EQ(ep["reliability"], "reliable") << e.topic;
        EXPECT_EQ(ep["durability"], e.durability) << e.topic;
      }
    EXPECT_TRUE(found) << e.kind << " " << e.topic << " not discovered:\n" << out;
  }
  // Every endpoint the service has is on a ROS 2 topic ("rt/") with a ROS 2 type name.
  for (const json& ep : endpoints) {
    EXPECT_EQ(ep["topic"].get<std::string>().rfind("rt/drcmpc/", 0), 0u) << ep.dump();
    EXPECT_EQ(ep["type"].get<std::string>().rfind("drcmpc_msgs::msg::dds_::", 0), 0u) << ep.dump();
  }
  EXPECT_EQ(svc->stop(), 0);
}

TEST(Cyclone, GetsTheSamePlanAsTheFastDdsClientFieldByField) {
  // Cold solves only (warm_start_radius 0) and one worker: the two identical requests are the
  // same deterministic solve, whichever comes second.
  json planner = json::parse(std::ifstream(DRCMPC_SOURCE_DIR "/config/planner.json"));
  planner["warm_start_radius"] = 0.0;
  planner["dr_support"] = "reachable";       // so that dr_support and its margins travel too
  planner["solver"]["max_cpu_time"] = 30.0;  // a loaded machine must not cut one solve short
  const std::string planner_file = "/tmp/drcmpc-cyclone-planner-" + std::to_string(::getpid());
  std::ofstream(planner_file) << planner.dump();
  t::ServiceOptions o;
  o.workers = 1;
  o.extra = {{"planner_config", planner_file}};
  auto svc = t::startWithDds(o);  // its planner processes read the file whenever they start
  t::ServiceOracle oracle(*svc);  // with the planner file above, which service.json names

  DdsPlanClient fast(svc->domain(), kFastDdsProfile, "fastdds-client");
  ASSERT_TRUE(fast.waitForService(20s));
  for (const std::string planner_name : {"nmpc", "drcmpc"}) {
    const std::string id = "same-" + planner_name;
    const auto fast_reply = fast.plan(scenarioOne(planner_name, id), "", 30s);
    ASSERT_TRUE(fast_reply.has_value()) << planner_name;
    // The independent oracle checks the Fast DDS answer; Cyclone's must equal it field by field.
    oracle.expectAccepts(scenarioOne(planner_name, id), *fast_reply, " over Fast DDS");
    const json fast_json = rawJson(*fast_reply);
    const json cyclone_json = planCyclone(*svc, id, planner_name, 10.0);
    ASSERT_FALSE(cyclone_json.empty());
    EXPECT_TRUE(fast_json["status"] == "solved" || fast_json["status"] == "solved_soft")
        << fast_json.dump();
    EXPECT_EQ(cyclone_json["client_id"], "cyclone-client");
    EXPECT_FALSE(cyclone_json["states"].empty());
    if (planner_name == "drcmpc") {
      EXPECT_FALSE(cyclone_json["risk"].empty());
      EXPECT_EQ(cyclone_json["dr_support"], "reachable");
      EXPECT_EQ(cyclone_json["dr_support_margin"].size(), 1u);  // one row per obstacle
    } else {
      EXPECT_EQ(cyclone_json["dr_support"], "");
    }
    // Field by field, with the names of those that differ. NMPC's second cold solve is the
    // first one bit for bit; DRCMPC's condensed rows start their inner solves from the previous
    // ones, which moves the last bits of a few numbers (measured: 1 ulp), so its doubles agree
    // to 1e-9 relative. Strings, integers and flags are equal in both.
    const double tolerance = planner_name == "nmpc" ? 0.0 : 1e-9;
    const json a = fast_json.flatten(), b = cyclone_json.flatten();
    for (const auto& [pointer, value] : a.items()) {
      if (pointer == "/client_id" || isTiming(pointer)) continue;
      ASSERT_TRUE(b.contains(pointer)) << planner_name << ": Cyclone's response has no " << pointer;
      if (value.is_number_float() && b[pointer].is_number()) {
        const double x = value.get<double>(), y = b[pointer].get<double>();
        EXPECT_LE(std::abs(x - y), tolerance * std::max(1.0, std::abs(x)))
            << planner_name << ": " << pointer << " " << x << " vs " << y;
      } else {
        EXPECT_EQ(b[pointer], value) << planner_name << ": " << pointer;
      }
    }
    EXPECT_EQ(a.size(), b.size()) << planner_name << ": the responses have different fields";
  }
  EXPECT_EQ(oracle.checked(), 2) << "both answers were solved or solved_soft: the oracle saw both";
  EXPECT_EQ(svc->stop(), 0);
  std::remove(planner_file.c_str());
}

TEST(Cyclone, ALateSubscriberGetsTheActiveModel) {
  auto svc = t::startWithDds();
  // The model the service started with (the fixture, version 1)...
  std::string out;
  ASSERT_EQ(cyclone(*svc, "events", {"1"}, &out), 0) << out << svc->stderrText();
  auto events = jsonLines(out);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back()["name"], "fixture");
  EXPECT_EQ(events.back()["version"], 1);
  EXPECT_EQ(events.back()["previous_version"], 0);
  // ...and one activated later, before the Cyclone reader exists.
  HttpClient http(svc->url());
  ASSERT_EQ(http.post("/v1/train", json{{"config", t::tinyTrainConfig(9)}}.dump()).status, 202);
  bool activated = false;
  for (int k = 0; k < 600 && !activated; ++k) {
    const auto reply = http.get("/v1/models/fixture/versions");
    activated = reply.status == 200 && json::parse(reply.body)["active_version"] == 2;
    if (!activated) std::this_thread::sleep_for(100ms);
  }
  ASSERT_TRUE(activated) << svc->stderrText();
  ASSERT_EQ(cyclone(*svc, "events", {"2"}, &out), 0) << out << svc->stderrText();
  events = jsonLines(out);
  ASSERT_FALSE(events.empty());
  const json& last = events.back();
  EXPECT_EQ(last["event"], "activated");
  EXPECT_EQ(last["name"], "fixture");
  EXPECT_EQ(last["version"], 2);
  EXPECT_EQ(last["previous_version"], 1);
  EXPECT_EQ(last["time"].get<std::string>().back(), 'Z');
  EXPECT_EQ(svc->stop(), 0);
}

TEST(Cyclone, MalformedRequestsAreAnsweredInvalidNamingTheFieldAndTheServiceStaysUp) {
  auto svc = t::startWithDds(t::withoutSolveDeadline());  // the last plan must be `solved`
  json r = planCyclone(*svc, "negative-speed", "nmpc", -1.0);
  EXPECT_EQ(r["status"], "invalid");
  EXPECT_EQ(r["field"], "ego.v");
  EXPECT_NE(r["message"], "");
  r = planCyclone(*svc, "unknown-planner", "teb", 10.0);
  EXPECT_EQ(r["status"], "invalid");
  EXPECT_EQ(r["field"], "planner");
  r = planCyclone(*svc, "after-the-bad-ones", "nmpc", 10.0);  // and still planning
  EXPECT_EQ(r["status"], "solved");
  EXPECT_EQ(r["request_id"], "after-the-bad-ones");
  EXPECT_EQ(HttpClient(svc->url()).get("/v1/health").status, 200);
  EXPECT_EQ(svc->stop(), 0);
}
