// Hostile but legitimate local clients against the real service: slow and silent connections,
// lying Content-Lengths, floods of distinct label values. The service must keep serving a
// well-behaved client promptly and keep its memory bounded.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>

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

#include "hostile_client.h"
#include "service/token_file.h"
#include "service_process.h"
#include "service_requests.h"

using nlohmann::json;
namespace t = drcmpc::test;
using namespace drcmpc::test::hostile;

namespace {

std::string planText() { return t::scenarioOneBody("nmpc", "normal").dump(); }

}  // namespace

// Item 2: 100 connections that send a header byte now and then, or nothing, from ten peer
// addresses; a well-behaved client's plan request is still served, each time (how fast is
// printed here and measured by bench/hostile_bench.cpp).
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
  // Observable: the gate holds every hostile connection (and the asking one, from an address
  // of its own).
  ASSERT_TRUE(waitForGauge("127.0.0.12", svc.port(), "drcmpc_http_connections",
                           [](double n) { return n >= 101; }));
  httplib::Client normal("127.0.0.1", svc.port());
  normal.set_read_timeout(kHangTimeout);
  LatencyReport latency("plan beside 100 slow and silent connections");
  for (int round = 0; round < 5; ++round) {
    const auto start = Clock::now();
    auto r = normal.Post("/v1/plan", planText(), "application/json");
    latency.add(msSince(start));
    ASSERT_TRUE(r) << "round " << round << ": no answer within " << kHangTimeout.count() << " s";
    EXPECT_EQ(r->status, 200) << r->body;
    // Pacing, not synchronisation: the dribble goes on between the rounds.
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
  // Before the connections: the service's timers start after this, so the lower bounds below
  // hold however late this thread runs.
  const auto start = Clock::now();
  const int idle = connectFrom("127.0.0.1", svc.port());
  const int slow = connectFrom("127.0.0.1", svc.port());
  ASSERT_GE(idle, 0);
  ASSERT_GE(slow, 0);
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
  // Without the timeouts neither would end: the slow request's header never completes, and the
  // idle connection sends nothing. So kHangTimeout catches a missing timeout, and only a lower
  // bound (not closed before the configured time) is asserted; how late it came is printed.
  bool closed = false;
  readUntilClosed(idle, kHangTimeout, &closed);
  const double idle_ms = msSince(start);
  EXPECT_TRUE(closed);
  EXPECT_GE(idle_ms, 795.0);  // not before idle_timeout_ms (5 ms for rounding)
  const std::string answer = readUntilClosed(slow, kHangTimeout, &closed);
  const double slow_ms = msSince(start);
  stop = true;
  dribble.thread.join();
  EXPECT_EQ(statusOf(answer), 408) << answer;
  EXPECT_NE(answer.find("request_timeout_ms"), std::string::npos) << answer;
  EXPECT_TRUE(closed);
  EXPECT_GE(slow_ms, 995.0);  // not before request_timeout_ms
  std::printf(
      "[ latency  ] idle closed after %.0f ms (idle_timeout_ms 800), slow request 408 after "
      "%.0f ms (request_timeout_ms 1000); reported, not asserted\n",
      idle_ms, slow_ms);
  ::close(idle);
  ::close(slow);
}

// Items 2 and 9: a Content-Length over the limit (413) or not a whole number (400) is refused
// at once, without waiting for a body that never comes. A service that waited would answer 408
// when request_timeout_ms (here a minute) ran out, or nothing within kHangTimeout: the status
// tells, not a stopwatch (the time is printed).
TEST(Hostile, BadContentLengthIsRefusedAtOnce) {
  t::ServiceOptions o;
  o.extra = {{"http", {{"request_timeout_ms", 60000}}}};
  t::ServiceProcess svc(o);
  svc.start();
  LatencyReport latency("refusal of a bad Content-Length");
  for (const auto& [length, status] : std::vector<std::pair<std::string, int>>{
           {"1073741824", 413}, {"-1", 400}, {"12abc", 400}, {"99999999999999999999", 400}}) {
    const auto start = Clock::now();
    const t::RawReply r =
        t::rawHttp(svc.port(),
                   "POST /v1/plan HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: " + length +
                       "\r\nContent-Type: application/json\r\n\r\n{",
                   kHangTimeout);
    latency.add(msSince(start));
    EXPECT_EQ(r.status, status) << length << ": " << r.body;
    const json body = json::parse(r.body, nullptr, false);
    ASSERT_TRUE(body.is_object()) << r.body;
    EXPECT_EQ(body["error"]["field"], status == 413 ? "body" : "Content-Length") << r.body;
  }
}

// Item 2: at most http.max_connections_per_peer connections from one address; with
// http.at_peer_cap "refuse" the next one is refused at once (503) while other peers are served.
TEST(Hostile, ConnectionsPerPeerAreCapped) {
  t::ServiceOptions o;
  o.extra = {{"http", {{"max_connections_per_peer", 4}, {"at_peer_cap", "refuse"}}}};
  t::ServiceProcess svc(o);
  svc.start();
  // Observable, instead of a sleep: first the harness's start-up connection is gone (only the
  // asking one is open), then the gate holds the four (and the asking one).
  ASSERT_TRUE(waitForGauge("127.0.0.2", svc.port(), "drcmpc_http_connections",
                           [](double n) { return n == 1; }));
  std::vector<int> held;
  for (int k = 0; k < 4; ++k) held.push_back(connectFrom("127.0.0.7", svc.port()));
  ASSERT_TRUE(waitForGauge("127.0.0.2", svc.port(), "drcmpc_http_connections",
                           [](double n) { return n >= 5; }));
  const int extra = connectFrom("127.0.0.7", svc.port());
  ASSERT_GE(extra, 0);
  bool closed = false;
  const std::string answer = readUntilClosed(extra, kHangTimeout, &closed);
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
    // Interrupted while it runs (observable: its state), not while it waits for a worker.
    ASSERT_TRUE(waitFor(
        [&] {
          auto j = c.Get("/v1/jobs/" + id);
          return j && json::parse(j->body)["job"]["state"] == "running";
        },
        kHangTimeout));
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

// --- round two: slow readers, memory given back, blocking files, local users, framing -------

namespace {

std::string tempDir(const std::string& name) {
  const std::string dir = testing::TempDir() + "/" + name + "-" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

// Slow readers: 8 connections (twice http.threads) each pipeline 4 requests for an 8 MB file
// with a 1 KB receive buffer and never read. Their responses wait in the gate, not on request
// threads: a normal client's health and plan requests are answered (were the threads held,
// not before send_timeout_ms, a minute: kHangTimeout tells; the latencies are printed).
TEST(Hostile, SlowReadersOfLargeResponsesHoldNoThread) {
  const std::string dashboard = tempDir("hostile-slow-readers");
  std::ofstream(dashboard + "/index.html") << "<html></html>";
  std::ofstream(dashboard + "/big.txt") << std::string(8u << 20, 'x');
  t::ServiceOptions o;
  o.dashboard_dir = dashboard;
  o.extra = {{"http", {{"threads", 4}, {"send_timeout_ms", 60000}}}};
  t::ServiceProcess svc(o);
  svc.start();
  std::vector<int> readers;
  for (int k = 0; k < 8; ++k) {
    const int fd = connectFrom("127.0.0.3", svc.port(), 1024);
    ASSERT_GE(fd, 0);
    std::string pipelined;
    for (int r = 0; r < 4; ++r) pipelined += "GET /big.txt HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
    ASSERT_TRUE(sendAll(fd, pipelined));
    readers.push_back(fd);
  }
  // Observable: every slow reader's first response is waiting for its client.
  EXPECT_TRUE(waitForGauge("127.0.0.2", svc.port(), "drcmpc_http_connections_sending",
                           [](double n) { return n >= 8; }));
  httplib::Client normal("127.0.0.1", svc.port());
  normal.set_read_timeout(kHangTimeout);
  normal.set_connection_timeout(kHangTimeout);
  LatencyReport latency("health and plan beside 8 slow readers");
  for (int k = 0; k < 20; ++k) {
    const auto start = Clock::now();
    auto r = k % 4 == 0 ? normal.Post("/v1/plan", planText(), "application/json")
                        : normal.Get("/v1/health");
    latency.add(msSince(start));
    ASSERT_TRUE(r) << "request " << k << " got no answer within " << kHangTimeout.count() << " s";
    EXPECT_EQ(r->status, 200) << r->body;
  }
  // Each slow reader holds one response: its pipelined next requests are not read yet.
  EXPECT_EQ(metric("127.0.0.2", svc.port(), "drcmpc_http_connections_sending"), 8);
  for (int fd : readers) ::close(fd);
  std::filesystem::remove_all(dashboard);
}

// Rejected bodies give memory back: 16 clients at once, 4 times each, post 1 MB bodies of 349,000
// empty arrays. Each is refused while it is parsed (400 too_large, before the rest is built) and
// the service's resident memory returns to within 1.2x of what it was before.
TEST(Hostile, RejectedLargeBodiesGiveTheirMemoryBack) {
  t::ServiceProcess svc;
  svc.start();
  httplib::Client c("127.0.0.1", svc.port());
  for (int k = 0; k < 20; ++k) {
    auto r = c.Post("/v1/plan", planText(), "application/json");
    ASSERT_TRUE(r);
    r = c.Post("/v1/plan", R"({"planner": "nmpc"})", "application/json");
    ASSERT_TRUE(r);
  }
  const long before = rssKb(svc.pid());
  std::string body = R"({"planner": "nmpc", "request_id": "big", "obstacles": [)";
  for (int k = 0; k < 349000; ++k) body += "[],";
  body += "[]]}";
  ASSERT_LT(body.size(), 1u << 20);
  std::atomic<int> too_large{0}, answered{0};
  std::vector<std::thread> clients;
  for (int k = 0; k < 16; ++k)
    clients.emplace_back([&] {
      httplib::Client h("127.0.0.1", svc.port());
      h.set_read_timeout(30, 0);
      for (int round = 0; round < 4; ++round) {
        auto r = h.Post("/v1/plan", body, "application/json");
        if (!r) continue;
        ++answered;
        if (r->status == 400 && r->body.find("\"too_large\"") != std::string::npos) ++too_large;
      }
    });
  for (auto& th : clients) th.join();
  EXPECT_EQ(answered, 64);
  EXPECT_EQ(too_large, 64);
  long after = 0;
  const bool back = waitFor(
      [&] {
        after = rssKb(svc.pid());
        return after <= before * 12 / 10;
      },
      std::chrono::seconds(10));
  EXPECT_TRUE(back) << "RSS " << before << " kB before, " << after << " kB after";
}

// Training files are opened without blocking: a FIFO (or anything not a regular file) named as
// a scenario is refused at once, a NUL byte in a path is refused rather than cut, and the
// errors name the field without the service's own folders.
TEST(Hostile, BlockingOrCutTrainingFilesAreRefusedAtOnce) {
  const std::string dir = tempDir("hostile-fifo");
  ASSERT_EQ(::mkfifo((dir + "/fifo.json").c_str(), 0600), 0);
  std::filesystem::copy_file(std::string(DRCMPC_SOURCE_DIR) + "/config/scenarios/data_case1.json",
                             dir + "/real.json");
  t::ServiceOptions o;
  o.extra = {{"training_base_dir", dir}, {"training_files_dir", dir}};
  t::ServiceProcess svc(o);
  svc.start();
  std::vector<std::thread> posts;
  std::atomic<int> refused{0};
  std::vector<std::string> bodies(16);
  for (int k = 0; k < 16; ++k)
    posts.emplace_back([&, k] {
      // A FIFO opened blocking would hold the request for good: kHangTimeout tells.
      httplib::Client c("127.0.0.1", svc.port());
      c.set_read_timeout(kHangTimeout);
      json config = t::tinyTrainConfig();
      config["data"]["cases"] = {"fifo.json"};
      auto r = c.Post("/v1/train", json{{"config", config}}.dump(), "application/json");
      if (!r) return;
      bodies[k] = r->body;
      if (r->status == 400 &&
          json::parse(r->body)["error"]["field"] == "config.data.cases[0].file" &&
          r->body.find("not a regular file") != std::string::npos &&
          r->body.find(dir) == std::string::npos)
        ++refused;
    });
  httplib::Client normal("127.0.0.1", svc.port());
  normal.set_read_timeout(kHangTimeout);
  auto h = normal.Get("/v1/health");
  ASSERT_TRUE(h);
  EXPECT_EQ(h->status, 200);
  for (auto& th : posts) th.join();
  EXPECT_EQ(refused, 16) << bodies[0];
  json config = t::tinyTrainConfig();
  config["data"]["cases"] = {std::string("real.json\0../fifo.json", 22)};
  auto r = normal.Post("/v1/train", json{{"config", config}}.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400) << r->body;
  EXPECT_NE(r->body.find("NUL"), std::string::npos) << r->body;
  // A file that is not valid JSON: named relative to training_base_dir, not by its full path.
  std::ofstream(dir + "/broken.json") << "{ not json";
  config["data"]["cases"] = {"broken.json"};
  r = normal.Post("/v1/train", json{{"config", config}}.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400) << r->body;
  EXPECT_EQ(r->body.find(dir), std::string::npos) << r->body;
  svc.stop();
  std::filesystem::remove_all(dir);
}

// One local user holding max_connections_per_peer idle connections does not lock out a second
// one from the same address (every local client is 127.0.0.1): the new connection replaces the
// longest-idle one and is served at once.
TEST(Hostile, ASecondLocalUserIsServedWhileTheFirstHoldsThePeerCap) {
  t::ServiceOptions o;
  o.extra = {{"http", {{"max_connections_per_peer", 4}, {"idle_timeout_ms", 60000}}}};
  t::ServiceProcess svc(o);
  svc.start();
  // The harness's own start-up connection (from 127.0.0.1) must be gone first: while the gate
  // still holds it, it counts against 127.0.0.1's cap, and the fourth connection below would
  // replace it (or, were it closed a moment later, leave three). Observable: only the asking
  // connection (from another address) is open.
  ASSERT_TRUE(waitForGauge("127.0.0.2", svc.port(), "drcmpc_http_connections",
                           [](double n) { return n == 1; }));
  std::vector<int> held;
  for (int k = 0; k < 4; ++k) held.push_back(connectFrom("127.0.0.1", svc.port()));
  // Observable: the four are open (asked from another address; the gauge counts itself too).
  ASSERT_TRUE(waitForGauge("127.0.0.2", svc.port(), "drcmpc_http_connections",
                           [](double n) { return n >= 5; }));
  // Locked out, the second user would wait for idle_timeout_ms (a minute): kHangTimeout tells.
  httplib::Client second("127.0.0.1", svc.port());
  second.set_read_timeout(kHangTimeout);
  const auto start = Clock::now();
  auto r = second.Get("/v1/health");
  LatencyReport latency("second local user at the peer cap");
  latency.add(msSince(start));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  // The longest-idle connection of the first user made room.
  bool closed = false;
  readUntilClosed(held[0], kHangTimeout, &closed);
  EXPECT_TRUE(closed);
  for (int fd : held) ::close(fd);
}

// Strict framing: after a refusal that says "Connection: close" the connection closes (the rest
// is not a next request); a header name with a space, an HTTP/1.1 request without Host, two
// Origin headers and a bearer token with whitespace after it are refused.
TEST(Hostile, AmbiguousFramingIsRefused) {
  t::ServiceOptions o;
  o.token = kToken;
  t::ServiceProcess svc(o);
  svc.start();
  const std::string smuggled = "GET /v1/models HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  std::string answer = exchange("127.0.0.1", svc.port(),
                                "POST /v1/plan HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                "Content-Type: application/json\r\n\r\n" +
                                    smuggled);
  EXPECT_EQ(statusOf(answer), 411) << answer;
  EXPECT_EQ(responseCount(answer), 1) << answer;
  answer = exchange("127.0.0.1", svc.port(),
                    "POST /v1/plan HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json"
                    "\r\nContent-Length : 2\r\n\r\n{}" +
                        smuggled);
  EXPECT_EQ(statusOf(answer), 400) << answer;
  EXPECT_EQ(responseCount(answer), 1) << answer;
  answer = exchange("127.0.0.1", svc.port(), "GET /v1/health HTTP/1.1\r\n\r\n");
  EXPECT_EQ(statusOf(answer), 400) << answer;
  EXPECT_NE(answer.find("\"field\":\"Host\""), std::string::npos) << answer;
  const std::string own = "http://127.0.0.1:" + std::to_string(svc.port());
  const std::string activate_body = R"({"version": 1})";
  auto activate = [&](const std::string& headers) {
    return exchange("127.0.0.1", svc.port(),
                    "POST /v1/models/fixture/activate HTTP/1.1\r\nHost: 127.0.0.1:" +
                        std::to_string(svc.port()) +
                        "\r\nContent-Type: application/json\r\nConnection: close\r\n"
                        "Content-Length: " +
                        std::to_string(activate_body.size()) + "\r\n" + headers + "\r\n" +
                        activate_body);
  };
  answer = activate("Authorization: Bearer " + kToken + "\r\n");
  EXPECT_EQ(statusOf(answer), 200) << answer;
  answer = activate("Authorization: Bearer " + kToken + "\r\nOrigin: " + own +
                    "\r\nOrigin: http://evil.example\r\n");
  EXPECT_EQ(statusOf(answer), 400) << answer;
  EXPECT_NE(answer.find("\"field\":\"Origin\""), std::string::npos) << answer;
  answer = activate("Authorization: Bearer " + kToken + " \r\n");
  EXPECT_NE(statusOf(answer), 200) << answer;
  EXPECT_NE(answer.find("\"field\":\"Authorization\""), std::string::npos) << answer;
}

// Physical bounds on the numbers of a request (request_bounds): refused 400 naming the field,
// never planned into a fallback. Ids are limited in characters, not bytes.
TEST(Hostile, UnphysicalNumbersAreRefusedNamingTheField) {
  t::ServiceProcess svc;
  svc.start();
  httplib::Client c("127.0.0.1", svc.port());
  auto field_of = [&](const json& body, const char* path = "/v1/plan") {
    auto r = c.Post(path, body.dump(), "application/json");
    if (!r) return std::string("no answer");
    if (r->status != 400) return std::to_string(r->status) + " " + r->body.substr(0, 200);
    return json::parse(r->body)["error"]["field"].get<std::string>();
  };
  json far = t::scenarioOneBody("nmpc", "far", 1e19);
  EXPECT_EQ(field_of(far), "ego.px");
  for (const auto& [key, value] : std::vector<std::pair<std::string, double>>{
           {"epsilon", 1e308}, {"d_safe", 1e308}, {"alpha", 1e-308}}) {
    json b = t::scenarioOneBody("drcmpc", "risk");
    b[key] = value;
    EXPECT_EQ(field_of(b), key);
  }
  const json predict = {{"ego", {{"px", 0}, {"py", 0.5}, {"theta", 0}, {"v", 10}}},
                        {"obstacle", {{"px", 10}, {"py", 0.5}, {"theta", 0}, {"v", 1}}},
                        {"positions", json::array({{1e308, 0.0}})}};
  EXPECT_EQ(field_of(predict, "/v1/predict"), "positions[0]");
  // 64 characters of two bytes each: within the documented 64 characters.
  json wide = t::scenarioOneBody("nmpc", "wide");
  std::string id;
  for (int k = 0; k < 64; ++k) id += "\xc3\xa9";  // e-acute
  wide["obstacles"][0]["id"] = id;
  auto r = c.Post("/v1/plan", wide.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  // A 100,000-character planner name is not kept or echoed whole.
  json longname = t::scenarioOneBody("nmpc", "long-planner");
  longname["planner"] = std::string(100000, 'p');
  r = c.Post("/v1/plan", longname.dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_LT(r->body.size(), 1000u);
  auto log = c.Get("/v1/log?limit=1000");
  ASSERT_TRUE(log);
  EXPECT_EQ(log->body.find(std::string(1000, 'p')), std::string::npos);
}

// The training job queue is bounded (max_jobs_waiting): beyond it, 503 busy.
TEST(Hostile, TheTrainingQueueIsBounded) {
  t::ServiceOptions o;
  o.extra = {{"max_jobs_waiting", 2}};
  t::ServiceProcess svc(o);
  svc.start();
  httplib::Client c("127.0.0.1", svc.port());
  std::vector<int> statuses;
  for (int k = 0; k < 4; ++k) {
    auto r = c.Post("/v1/train", json{{"config", t::longTrainConfig()}}.dump(), "application/json");
    ASSERT_TRUE(r);
    statuses.push_back(r->status);
    if (k >= 2) {
      EXPECT_NE(r->body.find("max_jobs_waiting"), std::string::npos) << r->body;
    }
  }
  EXPECT_EQ(statuses, (std::vector<int>{202, 202, 503, 503}));
}

// A request sent on a kept-alive connection after SIGTERM gets 503 shutting_down, not a
// silent disconnect.
TEST(Hostile, ARequestAfterSigtermGets503ShuttingDown) {
  t::ServiceOptions o;
  o.extra = {{"http", {{"shutdown_grace_ms", 3000}}}};
  t::ServiceProcess svc(o);
  svc.start();
  const int fd = connectFrom("127.0.0.1", svc.port());
  ASSERT_GE(fd, 0);
  const std::string health = "GET /v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  ASSERT_TRUE(sendAll(fd, health));
  ASSERT_EQ(statusOf(readResponse(fd, kHangTimeout)), 200);
  svc.signal(SIGTERM);
  // Until the service has taken the signal, requests are answered as usual.
  std::string answer;
  for (int k = 0; k < 200; ++k) {
    if (!sendAll(fd, health)) break;
    answer = readResponse(fd, kHangTimeout);
    if (statusOf(answer) != 200) break;
  }
  EXPECT_EQ(statusOf(answer), 503) << answer;
  EXPECT_NE(answer.find("shutting_down"), std::string::npos) << answer;
  ::close(fd);
  EXPECT_EQ(svc.wait(), 0);
}
