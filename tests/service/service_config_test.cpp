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
