// Hostile but legitimate local clients against the real service: slow and silent connections,
// lying Content-Lengths, floods of distinct label values. The service must keep serving a
// well-behaved client promptly and keep its memory bounded.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

// clang-format off
#include <httplib.h>
// clang-format on
#include <gtest/gtest.h>

#include "service/token_file.h"
#include "service_process.h"
#include "service_requests.h"

using nlohmann::json;
namespace t = drcmpc::test;
using Clock = std::chrono::steady_clock;

namespace {

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// A TCP connection to the service from a chosen loopback source address (127.0.0.0/8 is all
// loopback), so that a test can play several peers.
int connectFrom(const std::string& source, int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in from{};
  from.sin_family = AF_INET;
  inet_pton(AF_INET, source.c_str(), &from.sin_addr);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&from), sizeof from) != 0) {
    ::close(fd);
    return -1;
  }
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<uint16_t>(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Everything the server sends until it closes or timeout passes; closed tells which.
std::string readUntilClosed(int fd, std::chrono::milliseconds timeout, bool* closed) {
  std::string in;
  *closed = false;
  const auto until = Clock::now() + timeout;
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
    if (left <= 0) return in;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left)) <= 0) return in;
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) {
      *closed = true;
      return in;
    }
    in.append(buf, static_cast<std::size_t>(n));
  }
}

// A thread joined when it goes out of scope (a failed ASSERT returns early), stop set first.
struct JoinedThread {
  std::atomic<bool>& stop;
  std::thread thread;
  ~JoinedThread() {
    stop = true;
    if (thread.joinable()) thread.join();
  }
};

int statusOf(const std::string& response) {
  if (response.rfind("HTTP/1.1 ", 0) != 0) return 0;
  return std::stoi(response.substr(9, 3));
}

long rssKb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

std::string planText() { return t::scenarioOneBody("nmpc", "normal").dump(); }

}  // namespace

// Item 2: 100 connections that send a header byte now and then, or nothing, from ten peer
// addresses; a well-behaved client's plan request is still served within a second, each time.
TEST(Hostile, SlowAndSilentConnectionsDoNotLockOutANormalClient) {
  t::ServiceOptions o;
  o.extra = {{"http", {{"threads", 4}, {"request_timeout_ms", 60000}, {"idle_timeout_ms", 60000}}}};
  t::ServiceProcess svc(o);
  svc.start();
  std::vector<int> slow, silent;
  for (int k = 0; k < 100; ++k) {
    const int fd = connectFrom(t::tag("127.0.0.", 2 + k % 10), svc.port());
    ASSERT_GE(fd, 0) << "connection " << k;
    (k % 2 == 0 ? slow : silent).push_back(fd);
  }
  std::atomic<bool> done{false};
  JoinedThread dribble{done, std::thread([&] {
                         const std::string header =
                             "POST /v1/plan HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ";
                         std::size_t at = 0;
                         while (!done) {
                           for (int fd : slow)
                             ::send(fd, &header[at % header.size()], 1, MSG_NOSIGNAL);
                           ++at;
                           std::this_thread::sleep_for(std::chrono::milliseconds(200));
                         }
                       })};
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // every hostile one is held
  httplib::Client normal("127.0.0.1", svc.port());
  normal.set_read_timeout(5, 0);
  for (int round = 0; round < 5; ++round) {
    const auto start = Clock::now();
    auto r = normal.Post("/v1/plan", planText(), "application/json");
    const double ms = msSince(start);
    ASSERT_TRUE(r) << "round " << round;
    EXPECT_EQ(r->status, 200) << r->body;
    EXPECT_LT(ms, 1000.0) << "round " << round;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  done = true;
  dribble.thread.join();
  // The hostile connections were held all along, not dropped (they are within every limit).
  for (int fd : silent) {
    pollfd p{fd, POLLIN, 0};
    EXPECT_EQ(::poll(&p, 1, 0), 0) << "a silent connection was closed early";
  }
  for (int fd : slow) ::close(fd);
  for (int fd : silent) ::close(fd);
}

// Item 2: a request must arrive whole within http.request_timeout_ms (408, then closed), and a
// connection with no request in progress is closed after http.idle_timeout_ms.
TEST(Hostile, SlowRequestsTimeOutAndIdleConnectionsClose) {
  t::ServiceOptions o;
  o.extra = {{"http", {{"request_timeout_ms", 1000}, {"idle_timeout_ms", 800}}}};
  t::ServiceProcess svc(o);
  svc.start();
  const int idle = connectFrom("127.0.0.1", svc.port());
  const int slow = connectFrom("127.0.0.1", svc.port());
  ASSERT_GE(idle, 0);
  ASSERT_GE(slow, 0);
  const auto start = Clock::now();
  std::atomic<bool> stop{false};
  JoinedThread dribble{stop, std::thread([slow, &stop] {
                         const std::string header =
                             "GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: aaaaaaaaaa";
                         for (char c : header) {
                           if (stop) return;
                           if (::send(slow, &c, 1, MSG_NOSIGNAL) <= 0) return;
                           std::this_thread::sleep_for(std::chrono::milliseconds(100));
                         }
                       })};
  bool closed = false;
  readUntilClosed(idle, std::chrono::milliseconds(5000), &closed);
  EXPECT_TRUE(closed);
  EXPECT_LT(msSince(start), 3000.0);
  const std::string answer = readUntilClosed(slow, std::chrono::milliseconds(5000), &closed);
  const double slow_ms = msSince(start);
  stop = true;
  dribble.thread.join();
  EXPECT_EQ(statusOf(answer), 408) << answer;
  EXPECT_NE(answer.find("request_timeout_ms"), std::string::npos) << answer;
  EXPECT_TRUE(closed);
  EXPECT_GE(slow_ms, 900.0);
  EXPECT_LT(slow_ms, 3000.0);
  ::close(idle);
  ::close(slow);
}

// Items 2 and 9: a Content-Length over the limit (413) or not a whole number (400) is refused
// at once, without waiting for a body that never comes.
TEST(Hostile, BadContentLengthIsRefusedAtOnce) {
  t::ServiceProcess svc;
  svc.start();
  for (const auto& [length, status] : std::vector<std::pair<std::string, int>>{
           {"1073741824", 413}, {"-1", 400}, {"12abc", 400}, {"99999999999999999999", 400}}) {
    const auto start = Clock::now();
    const t::RawReply r = t::rawHttp(
        svc.port(), "POST /v1/plan HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: " + length +
                        "\r\nContent-Type: application/json\r\n\r\n{");
    EXPECT_EQ(r.status, status) << length << ": " << r.body;
    EXPECT_LT(msSince(start), 1000.0) << length;
    const json body = json::parse(r.body, nullptr, false);
    ASSERT_TRUE(body.is_object()) << r.body;
    EXPECT_EQ(body["error"]["field"], status == 413 ? "body" : "Content-Length") << r.body;
  }
}

// Item 2: at most http.max_connections_per_peer connections from one address; the next one is
// refused at once (503) while other peers are served.
TEST(Hostile, ConnectionsPerPeerAreCapped) {
  t::ServiceOptions o;
  o.extra = {{"http", {{"max_connections_per_peer", 4}}}};
  t::ServiceProcess svc(o);
  svc.start();
  std::vector<int> held;
  for (int k = 0; k < 4; ++k) held.push_back(connectFrom("127.0.0.7", svc.port()));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const int extra = connectFrom("127.0.0.7", svc.port());
  ASSERT_GE(extra, 0);
  bool closed = false;
  const std::string answer = readUntilClosed(extra, std::chrono::milliseconds(3000), &closed);
  EXPECT_EQ(statusOf(answer), 503) << answer;
  EXPECT_NE(answer.find("max_connections_per_peer"), std::string::npos) << answer;
  EXPECT_TRUE(closed);
  httplib::Client normal("127.0.0.1", svc.port());
  auto r = normal.Get("/v1/health");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  for (int fd : held) ::close(fd);
  ::close(extra);
}

// Item 9: a method a route does not have gets 405 with or without a body.
TEST(Hostile, BodylessPutOnAGetRouteIs405) {
  t::ServiceProcess svc;
  svc.start();
  for (const std::string method : {"PUT", "PATCH"}) {
    const t::RawReply r =
        t::rawHttp(svc.port(), method + " /v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
    EXPECT_EQ(r.status, 405) << method << ": " << r.body;
  }
}

// Item 1: 1,000 requests with distinct invalid planner names leave the service's memory and
// its /metrics where they were: label values come from fixed sets.
TEST(Hostile, DistinctInvalidPlannerNamesLeaveMemoryAndMetricsBounded) {
  t::ServiceProcess svc;
  svc.start();
  httplib::Client c("127.0.0.1", svc.port());
  auto flood = [&](int from, int count) {
    for (int k = from; k < from + count; ++k) {
      json b = t::scenarioOneBody("nmpc", "flood");
      b["planner"] = t::tag(std::string(2000, 'p'), k);
      auto r = c.Post("/v1/plan", b.dump(), "application/json");
      ASSERT_TRUE(r);
      ASSERT_EQ(r->status, 400) << r->body;
    }
  };
  flood(0, 50);  // the first refusals allocate what every later one reuses
  auto before = c.Get("/metrics");
  ASSERT_TRUE(before);
  const long rss_before = rssKb(svc.pid());
  flood(50, 1000);
  auto after = c.Get("/metrics");
  ASSERT_TRUE(after);
  const long rss_after = rssKb(svc.pid());
  EXPECT_LE(after->body.size(), before->body.size() * 1.05)
      << "/metrics grew from " << before->body.size() << " to " << after->body.size();
  EXPECT_LE(rss_after, rss_before * 1.05) << "RSS grew from " << rss_before << " kB";
  EXPECT_NE(after->body.find("planner=\"invalid\""), std::string::npos);
  EXPECT_EQ(after->body.find("pppp"), std::string::npos);
}

// Items 3, 4, 6 and 7: what the service used to accept silently is refused, naming the field.
TEST(Hostile, StrictInputIsRefusedNamingTheField) {
  t::ServiceProcess svc;
  svc.start();
  httplib::Client c("127.0.0.1", svc.port());
  auto fieldOf = [&](const std::string& path, const std::string& body) {
    auto r = c.Post(path, body, "application/json");
    if (!r) return std::string("no answer");
    if (r->status != 400) return "status " + std::to_string(r->status) + ": " + r->body;
    return json::parse(r->body)["error"]["field"].get<std::string>();
  };
  auto plan = [&](const std::function<void(json&)>& change) {
    json b = t::scenarioOneBody("nmpc", "strict");
    change(b);
    return fieldOf("/v1/plan", b.dump());
  };
  // 3: unknown fields below the top level.
  EXPECT_EQ(plan([](json& b) { b["obstacles"][0]["vx"] = 99; }), "obstacles[0].vx");
  EXPECT_EQ(plan([](json& b) { b["ego"]["vx"] = 1; }), "ego.vx");
  EXPECT_EQ(plan([](json& b) {
              b["u_prev"] = {{"a", 0}, {"delta", 0}, {"jerk", 0}};
            }),
            "u_prev.jerk");
  // 4: a key given twice (nlohmann::json would keep the last: NMPC instead of DRCMPC).
  std::string dup = t::scenarioOneBody("drcmpc", "dup").dump();
  dup.insert(dup.size() - 1, R"(,"planner":"nmpc")");
  EXPECT_EQ(fieldOf("/v1/plan", dup), "planner");
  // 6: unbounded values and strings, missing and empty ids.
  EXPECT_EQ(plan([](json& b) { b["obstacles"][0]["px"] = 1e308; }), "obstacles[0].px");
  EXPECT_EQ(plan([](json& b) { b["obstacles"][0]["v"] = 1e12; }), "obstacles[0].v");
  EXPECT_EQ(plan([](json& b) { b["obstacles"][0].erase("id"); }), "obstacles[0].id");
  EXPECT_EQ(plan([](json& b) { b["obstacles"][0]["id"] = ""; }), "obstacles[0].id");
  EXPECT_EQ(plan([](json& b) { b["obstacles"][0]["id"] = std::string(1000, 'o'); }),
            "obstacles[0].id");
  EXPECT_EQ(plan([](json& b) { b["request_id"] = std::string(10000, 'r'); }), "request_id");
  // 7: /v1/predict validates like /v1/plan.
  const json predict = {{"ego", {{"px", 0}, {"py", 0.5}, {"theta", 0}, {"v", -5}}},
                        {"obstacle", {{"px", 10}, {"py", 0.5}, {"theta", 0}, {"v", 1}}},
                        {"positions", json::array()}};
  EXPECT_EQ(fieldOf("/v1/predict", predict.dump()), "ego.v");
  json far = predict;
  far["ego"]["v"] = 10;
  far["obstacle"]["v"] = 1e12;
  EXPECT_EQ(fieldOf("/v1/predict", far.dump()), "obstacle.v");
  // Nothing of it was planned or logged; a good request is still served.
  auto ok = c.Post("/v1/plan", planText(), "application/json");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200) << ok->body;
}

namespace {

const std::string kToken = "hostile-token-0123456789";

httplib::Headers bearer() { return {{"Authorization", "Bearer " + kToken}}; }

}  // namespace

// Item 5: a web page in a local browser can send text/plain or form bodies to any origin, with
// no preflight: every POST must be application/json (415), and a request a browser marks as
// coming from another origin is refused (403), even with the token.
TEST(Hostile, CrossSiteRequestsAreRefused) {
  t::ServiceOptions o;
  o.token = kToken;
  t::ServiceProcess svc(o);
  svc.start();
  httplib::Client c("127.0.0.1", svc.port());
  const std::string activate = "/v1/models/fixture/activate";
  for (const char* type :
       {"text/plain", "application/x-www-form-urlencoded", "multipart/form-data"}) {
    auto r = c.Post(activate, bearer(), R"({"version": 1})", type);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 415) << type << ": " << r->body;
    EXPECT_EQ(json::parse(r->body)["error"]["field"], "Content-Type");
    r = c.Post("/v1/plan", planText(), type);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 415) << type;
  }
  httplib::Headers evil = bearer();
  evil.emplace("Origin", "http://evil.example");
  auto r = c.Post(activate, evil, R"({"version": 1})", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 403) << r->body;
  EXPECT_EQ(json::parse(r->body)["error"]["field"], "Origin");
  // The service's own pages (the dashboard) send their own origin.
  httplib::Headers own = bearer();
  own.emplace("Origin", "http://127.0.0.1:" + std::to_string(svc.port()));
  r = c.Post(activate, own, R"({"version": 1})", "application/json; charset=utf-8");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
}

// Item 5: with no token configured, --token-file makes one (owner-only) and keeps it.
TEST(Hostile, TokenFileIsMadeOnceAndPrivate) {
  const std::string path = testing::TempDir() + "/hostile-token-" + std::to_string(::getpid());
  std::filesystem::remove(path);
  const std::string token = drcmpc::service::loadOrCreateToken(path);
  EXPECT_EQ(token.size(), 32u);
  EXPECT_EQ(token.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_EQ(std::filesystem::status(path).permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  EXPECT_EQ(drcmpc::service::loadOrCreateToken(path), token);
  EXPECT_NE(drcmpc::service::loadOrCreateToken(path + "-other"), token);
  std::filesystem::remove(path);
  std::filesystem::remove(path + "-other");
}

// Item 8: a posted training configuration reads scenario files inside training_files_dir only,
// and an error never quotes a file's contents.
TEST(Hostile, TrainingConfigurationsCannotReadOtherFiles) {
  t::ServiceOptions o;
  o.token = kToken;
  t::ServiceProcess svc(o);
  svc.start();
  httplib::Client c("127.0.0.1", svc.port());
  for (const std::string path :
       {"/etc/passwd", "../../../../../../etc/passwd", "../../CMakeLists.txt", "../../.git/HEAD"}) {
    json config = t::tinyTrainConfig();
    config["data"]["cases"] = {path};
    auto r = c.Post("/v1/train", bearer(), json{{"config", config}}.dump(), "application/json");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400) << path << ": " << r->body;
    EXPECT_EQ(json::parse(r->body)["error"]["field"], "config.data.cases[0]") << r->body;
    EXPECT_EQ(r->body.find("root:"), std::string::npos) << r->body;
    EXPECT_EQ(r->body.find("cmake_minimum"), std::string::npos) << r->body;
  }
  // A file inside that is not a scenario: its error names the syntax problem, not its text.
  json config = t::tinyTrainConfig();
  config["data"]["cases"] = {"../requests/../../docs/../config/planner.json"};
  auto r = c.Post("/v1/train", bearer(), json{{"config", config}}.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400) << r->body;
}

// Item 9: a job that a restart interrupted reads as failed afterwards, not as unknown.
TEST(Hostile, AJobInterruptedByARestartReadsFailed) {
  t::ServiceOptions o;
  o.token = kToken;
  t::ServiceProcess svc(o);
  svc.start();
  std::string id;
  {
    httplib::Client c("127.0.0.1", svc.port());
    auto r = c.Post("/v1/train", bearer(), json{{"config", t::longTrainConfig()}}.dump(),
                    "application/json");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 202) << r->body;
    id = json::parse(r->body)["job"]["id"];
    for (int k = 0; k < 200; ++k) {
      auto j = c.Get("/v1/jobs/" + id);
      ASSERT_TRUE(j);
      if (json::parse(j->body)["job"]["state"] == "running") break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  svc.kill9();
  svc.start();
  httplib::Client c("127.0.0.1", svc.port());
  auto r = c.Get("/v1/jobs/" + id);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  const json job = json::parse(r->body)["job"];
  EXPECT_EQ(job["state"], "failed");
  EXPECT_NE(job["error"].get<std::string>().find("stopped"), std::string::npos) << job.dump();
}

// Item 9: drcmpc-client refuses a bad client_id itself with status 2 (an invalid request), not
// 3 (no answer).
TEST(Hostile, ClientRefusesABadClientIdWithStatus2) {
  const std::string file = testing::TempDir() + "/hostile-bad-client-id.json";
  json body = t::scenarioOneBody("nmpc", "bad-client");
  body["client_id"] = "has space'quote";
  std::ofstream(file) << body.dump();
  std::string out, err;
  const int status = t::runCommand(
      {t::clientBinary(), "plan", "--dds", file, "--domain", "231", "--timeout-ms", "500"}, &out,
      &err);
  EXPECT_EQ(status, 2) << err;
  EXPECT_NE(err.find("client_id"), std::string::npos) << err;
  std::filesystem::remove(file);
}
