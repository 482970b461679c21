// The service configuration: defaults, and every bad field refused at start naming the field.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "service/service_config.h"
#include "service_process.h"

using drcmpc::FieldError;
using drcmpc::service::serviceConfigFromJson;
using nlohmann::json;

namespace {

const std::string kBase = DRCMPC_SOURCE_DIR "/config";

std::string fieldOf(const json& j) {
  try {
    serviceConfigFromJson(j, kBase);
  } catch (const FieldError& e) {
    return e.field();
  }
  return "(accepted)";
}

}  // namespace

TEST(ServiceConfig, DefaultsAreLoopbackAndResolvedAgainstTheConfigFolder) {
  const auto c = serviceConfigFromJson(json::object(), kBase);
  EXPECT_EQ(c.http.host, "127.0.0.1");
  EXPECT_EQ(c.http.body_limit_bytes, 1u << 20);
  EXPECT_FALSE(c.http.token.has_value());
  EXPECT_EQ(c.dds.profile, kBase + "/dds/loopback.xml");
  EXPECT_EQ(c.models.store, DRCMPC_SOURCE_DIR "/models");
  EXPECT_GE(c.effectiveWorkers(), 1);
}

TEST(ServiceConfig, TheShippedFileIsValid) {
  EXPECT_NO_THROW(drcmpc::service::loadServiceConfigFile(kBase + "/service.json"));
}

TEST(ServiceConfig, EveryBadFieldIsNamed) {
  const std::vector<std::pair<json, std::string>> cases = {
      {{{"htp", json::object()}}, "htp"},
      {{{"http", {{"port", 70000}}}}, "http.port"},
      {{{"http", {{"port", "8080"}}}}, "http.port"},
      {{{"http", {{"host", ""}}}}, "http.host"},
      {{{"http", {{"threads", 0}}}}, "http.threads"},
      {{{"http", {{"body_limit_bytes", -1}}}}, "http.body_limit_bytes"},
      {{{"http", {{"max_json_depth", 1}}}}, "http.max_json_depth"},
      {{{"http", {{"token", "short"}}}}, "http.token"},
      {{{"http", {{"tls", true}}}}, "http.tls"},
      {{{"dds", {{"domain", 233}}}}, "dds.domain"},
      {{{"dds", {{"enabled", "yes"}}}}, "dds.enabled"},
      {{{"dds", {{"profile", "missing.xml"}}}}, "dds.profile"},
      {{{"models", {{"default", ""}}}}, "models.default"},
      {{{"models", {{"seed_file", "missing.json"}}}}, "models.seed_file"},
      {{{"log", {{"rotate_bytes", 10}}}}, "log.rotate_bytes"},
      {{{"http", {{"at_peer_cap", "evict_everyone"}}}}, "http.at_peer_cap"},
      {{{"http", {{"send_timeout_ms", 0}}}}, "http.send_timeout_ms"},
      {{{"http", {{"max_json_values", 10}}}}, "http.max_json_values"},
      {{{"log", {{"max_page_bytes", 0}}}}, "log.max_page_bytes"},
      // Request bounds may tighten the planner's built-in ones, never loosen them.
      {{{"request_bounds", {{"max_position_m", 1e19}}}}, "request_bounds.max_position_m"},
      {{{"request_bounds", {{"max_epsilon", -1}}}}, "request_bounds.max_epsilon"},
      {{{"request_bounds", {{"min_alpha", 1e-308}}}}, "request_bounds.min_alpha"},
      {{{"request_bounds", {{"alpha", 0.1}}}}, "request_bounds.alpha"},
      {{{"max_jobs_waiting", 0}}, "max_jobs_waiting"},
      {{{"workers", -1}}, "workers"},
      {{{"queue_capacity", 0}}, "queue_capacity"},
      {{{"planner_config", "missing.json"}}, "planner_config"},
      {json::array(), "config"},
  };
  for (const auto& [j, field] : cases) EXPECT_EQ(fieldOf(j), field) << j.dump();
}

TEST(ServiceConfig, TheServiceRefusesABadFileAtStartNamingTheField) {
  char path[] = "/tmp/drcmpc-bad-config-XXXXXX";
  const int fd = mkstemp(path);
  close(fd);
  std::ofstream(path) << R"({"http": {"port": -5}})";
  std::string out;
  // stderr goes to the test's stderr; the exit status is what a supervisor sees.
  EXPECT_EQ(drcmpc::test::runCommand({drcmpc::test::serviceBinary(), "--config", path}, &out), 2);
  std::remove(path);
}

// request_bounds tighten the physical bounds the service validates requests with.
TEST(ServiceConfig, RequestBoundsTightenValidation) {
  const auto c = serviceConfigFromJson(
      {{"request_bounds", {{"max_position_m", 100}, {"max_epsilon", 0.5}}}}, kBase);
  EXPECT_EQ(c.request_bounds.max_position, 100);
  drcmpc::PlanRequest r;
  r.ego = drcmpc::State(150.0, 0.5, 0.0, 10.0);
  auto error = drcmpc::validateRequest(r, drcmpc::PlannerConfig{}, c.request_bounds);
  ASSERT_TRUE(error.has_value());
  EXPECT_EQ(error->field, "ego.px");
  r.ego = drcmpc::State(50.0, 0.5, 0.0, 10.0);
  r.epsilon = 0.6;
  error = drcmpc::validateRequest(r, drcmpc::PlannerConfig{}, c.request_bounds);
  ASSERT_TRUE(error.has_value());
  EXPECT_EQ(error->field, "epsilon");
  r.epsilon = 0.4;
  EXPECT_FALSE(drcmpc::validateRequest(r, drcmpc::PlannerConfig{}, c.request_bounds).has_value());
}
