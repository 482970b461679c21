// drcmpc-client drive against the real service: the simulator's world closed-loop, the ego's plan
// of every step requested over HTTP or DDS. Checks the episode log it writes, the service's
// response log (one line per step for the drive's client), and that the trajectories are those
// of `drcmpc simulate` with the same seed and planner configuration. Also: options, an
// unreachable service, and a busy one (a fake front that answers 503 busy).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <thread>
// Eigen before httplib.h (httplib pulls <resolv.h>, whose _res macro breaks Eigen).
#include <Eigen/Dense>
// clang-format off
#include <httplib.h>
// clang-format on

#include "clients/http_client.h"
#include "io/episode_log.h"
#include "service_oracle.h"
#include "service_process.h"

using drcmpc::clients::HttpClient;
using nlohmann::json;
namespace fs = std::filesystem;
namespace t = drcmpc::test;

namespace {

const std::string kScenario = DRCMPC_SOURCE_DIR "/config/scenarios/scenario1.json";
const std::string kPlannerConfig = DRCMPC_SOURCE_DIR "/config/planner.json";
const std::string kProfile = t::loopbackProfile();

struct Ran {
  int rc = -1;
  std::string out, err;
};

Ran run(const std::vector<std::string>& argv) {
  Ran r;
  r.rc = t::runCommand(argv, &r.out, &r.err);
  return r;
}

std::vector<std::string> driveArgs(const std::vector<std::string>& extra) {
  std::vector<std::string> a = {t::clientBinary(), "drive", "--scenario", kScenario};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// `drcmpc simulate` with the service's planner configuration: the local reference run.
Ran simulateLocally(const std::vector<std::string>& extra) {
  std::vector<std::string> a = {t::cliBinary(), "simulate", "--scenario",
                                kScenario,      "--config", kPlannerConfig};
  a.insert(a.end(), extra.begin(), extra.end());
  return run(a);
}

std::vector<json> records(const std::string& path) {
  const drcmpc::JsonLines lines = drcmpc::readJsonLinesFile(path);
  EXPECT_EQ(lines.torn_lines, 0) << path;
  return lines.records;
}

// A drcmpc-episode/1 log of Scenario I: header, `steps` step records, summary; plans with solver
// statuses; the ego went forward.
void expectEpisodeLog(const std::vector<json>& r, int steps, const std::string& planner,
                      const std::string& behavior) {
  ASSERT_EQ(r.size(), static_cast<size_t>(steps) + 2);
  const json& h = r.front();
  EXPECT_EQ(h["record"], "header");
  EXPECT_EQ(h["format"], "drcmpc-episode/1");
  EXPECT_EQ(h["scenario"], "scenario1");
  EXPECT_EQ(h["planner"], planner);
  EXPECT_EQ(h["agents"], json::array({"ego", "obstacle-1"}));
  EXPECT_EQ(h["behaviors"], json::array({behavior}));
  EXPECT_EQ(h["steps"], steps);
  const std::set<std::string> solver_statuses = {"solved", "solved_soft", "fallback"};
  for (int k = 0; k < steps; ++k) {
    const json& s = r[static_cast<size_t>(k) + 1];
    EXPECT_EQ(s["record"], "step");
    EXPECT_EQ(s["k"], k);
    EXPECT_EQ(s["request"]["request_id"], "scenario1-" + std::to_string(k));
    EXPECT_EQ(s["request"]["planner"], planner);
    EXPECT_EQ(s["response"]["request_id"], "scenario1-" + std::to_string(k));
    EXPECT_EQ(s["response"]["planner"], planner);
    EXPECT_TRUE(solver_statuses.count(s["response"]["status"].get<std::string>()))
        << "step " << k << ": " << s["response"]["status"];
    EXPECT_EQ(s["response"]["states"].size(), 9u);  // x(0..N), N = 8
  }
  const json& sum = r.back();
  EXPECT_EQ(sum["record"], "summary");
  EXPECT_EQ(sum["steps"], steps);
  int counted = 0;
  for (const auto& [status, n] : sum["statuses"].items()) {
    EXPECT_TRUE(solver_statuses.count(status)) << status;
    counted += n.get<int>();
  }
  EXPECT_EQ(counted, steps);
  // Forward: at least half of the initial 10 m/s over the episode.
  const double px0 = r[1]["states"]["ego"][0], px1 = sum["final_states"]["ego"][0];
  EXPECT_GT(px1 - px0, 0.5 * 10.0 * 0.1 * steps);
}

// Every line of the service's response log (GET /v1/log, page by page).
std::vector<json> serviceLog(const std::string& url) {
  HttpClient http(url);
  std::vector<json> out;
  std::uint64_t after = 0;
  for (;;) {
    const auto r = http.get("/v1/log?after=" + std::to_string(after) + "&limit=1000");
    EXPECT_EQ(r.status, 200) << r.body;
    if (r.status != 200) return out;
    const json page = json::parse(r.body);
    for (const json& rec : page["records"]) out.push_back(rec);
    if (page["records"].empty()) return out;
    after = page["next_after"];
  }
}

std::vector<json> linesOf(const std::vector<json>& log, const std::string& client_id) {
  std::vector<json> out;
  for (const json& l : log)
    if (l["client_id"] == client_id) out.push_back(l);
  return out;
}

// The service logged exactly one plan per step for the client, and they are the plans the
// episode log recorded (same request and response objects).
void expectOneLogLinePerStep(const std::vector<json>& episode, const std::vector<json>& lines,
                             const std::string& source) {
  ASSERT_EQ(lines.size(), episode.size() - 2);
  for (size_t k = 0; k < lines.size(); ++k) {
    EXPECT_EQ(lines[k]["source"], source);
    EXPECT_EQ(lines[k]["request"], episode[k + 1]["request"]) << "step " << k;
    EXPECT_EQ(lines[k]["response"]["states"], episode[k + 1]["response"]["states"]) << k;
    EXPECT_EQ(lines[k]["response"]["controls"], episode[k + 1]["response"]["controls"]) << k;
    EXPECT_EQ(lines[k]["response"]["status"], episode[k + 1]["response"]["status"]) << k;
  }
}

// Every step the service answered solved (or solved_soft) passes the independent oracle, checked
// with the model and planner configuration the service plans with; most steps must be among them
// (the service runs without a solve deadline), so that the check cannot pass on nothing.
void expectOracleAcceptsEpisode(const t::ServiceProcess& svc, const std::vector<json>& episode) {
  t::ServiceOracle oracle(svc);
  for (size_t k = 1; k + 1 < episode.size(); ++k)
    oracle.expectAccepts(episode[k]["request"], episode[k]["response"],
                         " at step " + std::to_string(k - 1) + " of the driven episode");
  EXPECT_GE(oracle.checked(), static_cast<int>(episode.size() - 2) * 3 / 4);
}

// Both logs' trajectories (every agent, every step, the final states) agree to `tol`, and so
// do the applied controls and the statuses.
void expectSameEpisode(const std::vector<json>& a, const std::vector<json>& b, double tol) {
  const auto ta = drcmpc::trajectoriesFromRecords(a), tb = drcmpc::trajectoriesFromRecords(b);
  ASSERT_EQ(ta.size(), 1u);
  ASSERT_EQ(tb.size(), 1u);
  ASSERT_EQ(ta[0].agent_ids, tb[0].agent_ids);
  ASSERT_EQ(ta[0].states.size(), tb[0].states.size());
  double worst = 0.0;
  for (size_t i = 0; i < ta[0].states.size(); ++i) {
    ASSERT_EQ(ta[0].states[i].size(), tb[0].states[i].size());
    for (size_t k = 0; k < ta[0].states[i].size(); ++k)
      worst = std::max(worst, (ta[0].states[i][k] - tb[0].states[i][k]).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, tol) << "largest state difference";
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 1; k + 1 < a.size(); ++k) {
    EXPECT_EQ(a[k]["response"]["status"], b[k]["response"]["status"]) << "step " << k - 1;
    const json &ua = a[k]["response"]["controls"][0], &ub = b[k]["response"]["controls"][0];
    for (int c = 0; c < 2; ++c)
      EXPECT_NEAR(ua[c].get<double>(), ub[c].get<double>(), tol) << "step " << k - 1;
  }
}

}  // namespace

// The episodes driven through the service must be those of `drcmpc simulate`, which has no solve
// deadline: so the service has none either (ServiceOptions::max_cpu_time). With the default
// 0.5 s, wall-clock, a loaded machine could end a solve at the time limit that the local run
// lets converge, and the episodes would differ for a reason that is not the closed loop's
// (t::withoutSolveDeadline).
TEST(Drive, HttpNmpcEpisodeIsTheLocalSimulationWithOneLogLinePerStep) {
  t::ServiceProcess svc(t::withoutSolveDeadline());
  svc.start();
  const std::string out = svc.dir() + "/drive.jsonl";
  const Ran d = run(
      driveArgs({"--via", "http", "--http", svc.url(), "--planner", "nmpc", "--behavior", "neutral",
                 "--seed", "7", "--steps", "15", "--client-id", "drive-http", "--out", out}));
  ASSERT_EQ(d.rc, 0) << d.out << d.err << svc.stderrText();
  EXPECT_NE(d.out.find("via " + svc.url() + " as client drive-http"), std::string::npos) << d.out;
  EXPECT_NE(d.out.find("statuses: solved="), std::string::npos) << d.out;  // the summary table
  EXPECT_NE(d.out.find("log: " + out), std::string::npos) << d.out;
  const auto episode = records(out);
  expectEpisodeLog(episode, 15, "nmpc", "neutral");
  EXPECT_TRUE(episode.front()["model"].is_null());  // NMPC uses no model
  expectOneLogLinePerStep(episode, linesOf(serviceLog(svc.url()), "drive-http"), "http");
  expectOracleAcceptsEpisode(svc, episode);

  // The same episode simulated locally. Neither run has a solve deadline, and the service's one
  // sequential client is always served by the same planner process, whose warm starts then
  // follow the local planner's: the episodes agree to the last bit (the JSON numbers
  // round-trip exactly).
  const std::string local = svc.dir() + "/local.jsonl";
  const Ran l = simulateLocally({"--planner", "nmpc", "--behavior", "neutral", "--seed", "7",
                                 "--steps", "15", "--out", local});
  ASSERT_EQ(l.rc, 0) << l.out << l.err;
  expectSameEpisode(episode, records(local), 1e-9);
  EXPECT_EQ(svc.stop(), 0);
}

TEST(Drive, DdsNmpcEpisodeIsTheLocalSimulationWithOneLogLinePerStep) {
  t::ServiceOptions o = t::withoutSolveDeadline();
  o.dds = true;
  t::ServiceProcess svc(o);
  svc.start();
  const std::string out = svc.dir() + "/drive.jsonl";
  const Ran d =
      run(driveArgs({"--via", "dds", "--domain", std::to_string(svc.domain()), "--profile",
                     kProfile, "--planner", "nmpc", "--behavior", "adversarial", "--seed", "3",
                     "--steps", "12", "--client-id", "drive-dds", "--out", out}));
  ASSERT_EQ(d.rc, 0) << d.out << d.err << svc.stderrText();
  EXPECT_NE(d.out.find("via DDS domain " + std::to_string(svc.domain())), std::string::npos);
  const auto episode = records(out);
  expectEpisodeLog(episode, 12, "nmpc", "adversarial");
  expectOneLogLinePerStep(episode, linesOf(serviceLog(svc.url()), "drive-dds"), "dds");
  expectOracleAcceptsEpisode(svc, episode);

  const std::string local = svc.dir() + "/local.jsonl";
  const Ran l = simulateLocally({"--planner", "nmpc", "--behavior", "adversarial", "--seed", "3",
                                 "--steps", "12", "--out", local});
  ASSERT_EQ(l.rc, 0) << l.out << l.err;
  expectSameEpisode(episode, records(local), 1e-9);
  EXPECT_EQ(svc.stop(), 0);
}

// DRCMPC with the service's default model (the fixture) against a local run with the same model
// file. DRCMPC solves take up to hundreds of milliseconds, so this one, more than the NMPC
// episodes, needs the service without a solve deadline (withoutSolveDeadline) to agree.
TEST(Drive, HttpDrcmpcEpisodeWithoutDeadlineIsTheLocalSimulation) {
  t::ServiceProcess svc(t::withoutSolveDeadline());
  svc.start();

  const std::string out = svc.dir() + "/drive.jsonl";
  const Ran d =
      run(driveArgs({"--via", "http", "--http", svc.url(), "--planner", "drcmpc", "--epsilon",
                     "0.2", "--model", "fixture@1", "--behavior", "adversarial", "--steps", "10",
                     "--client-id", "drive-dr", "--out", out}));
  ASSERT_EQ(d.rc, 0) << d.out << d.err << svc.stderrText();
  const auto episode = records(out);
  expectEpisodeLog(episode, 10, "drcmpc", "adversarial");
  EXPECT_EQ(episode.front()["epsilon"], 0.2);
  EXPECT_EQ(episode.front()["model"], json({{"name", "fixture"}, {"version", 1}}));
  for (size_t k = 1; k + 1 < episode.size(); ++k)
    EXPECT_EQ(episode[k]["response"]["model"]["name"], "fixture");
  expectOneLogLinePerStep(episode, linesOf(serviceLog(svc.url()), "drive-dr"), "http");
  expectOracleAcceptsEpisode(svc, episode);

  const std::string local = svc.dir() + "/local.jsonl";
  const Ran l = simulateLocally({"--planner", "drcmpc", "--epsilon", "0.2", "--model",
                                 svc.dir() + "/fixture.json", "--behavior", "adversarial",
                                 "--steps", "10", "--out", local});
  ASSERT_EQ(l.rc, 0) << l.out << l.err;
  expectSameEpisode(episode, records(local), 1e-9);
  EXPECT_EQ(svc.stop(), 0);
}

TEST(Drive, BadOptionsExitTwoNamingTheOption) {
  const std::string dir =
      fs::temp_directory_path() / ("drcmpc-drive-bad-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string out = dir + "/x.jsonl";
  struct Case {
    std::vector<std::string> args;
    std::string names;  // the stderr names this
  };
  const std::vector<Case> cases = {
      {{"--via", "http", "--out", out, "--scenario", dir + "/missing.json"}, "--scenario"},
      {{"--via", "pigeon", "--out", out}, "--via"},
      {{"--out", out}, "--via"},
      {{"--via", "http"}, "--out"},
      {{"--via", "http", "--out", out, "--planner", "mpc"}, "--planner"},
      {{"--via", "http", "--out", out, "--planner", "non_reactive"}, "--planner"},
      {{"--via", "http", "--out", out, "--behavior", "rude"}, "--behavior"},
      {{"--via", "http", "--out", out, "--steps", "0"}, "--steps"},
      {{"--via", "http", "--out", out, "--steps", "ten"}, "--steps"},
      {{"--via", "http", "--out", out, "--seed", "-1"}, "--seed"},
      {{"--via", "http", "--out", out, "--epsilon", "-0.1"}, "--epsilon"},
      {{"--via", "http", "--out", out, "--model", "bad name"}, "--model"},
      {{"--via", "http", "--out", out, "--model", "fixture@0"}, "--model"},
      {{"--via", "http", "--out", out, "--client-id", "has space"}, "--client-id"},
      {{"--via", "http", "--out", out, "--http", "127.0.0.1:8080"}, "--http"},
      {{"--via", "dds", "--out", out, "--http", "http://127.0.0.1:8080"}, "--http"},
      {{"--via", "http", "--out", out, "--domain", "3"}, "--domain"},
      {{"--via", "dds", "--out", out, "--domain", "999"}, "--domain"},
      {{"--via", "dds", "--out", out, "--profile", dir + "/none.xml"}, "--profile"},
      {{"--via", "http", "--out", dir + "/no/such/dir/x.jsonl"}, "--out"},
      {{"--via", "http", "--out", out, "--timeout-ms", "0"}, "--timeout-ms"},
      {{"--via", "http", "--out", out, "--config", dir + "/none.json"}, "--config"},
      {{"--via", "http", "--out", out, "--bogus", "1"}, "--bogus"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> argv = {t::clientBinary(), "drive"};
    // Every case but the first has a real scenario file.
    if (std::find(c.args.begin(), c.args.end(), "--scenario") == c.args.end()) {
      argv.push_back("--scenario");
      argv.push_back(kScenario);
    }
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    const Ran r = run(argv);
    std::string line;
    for (const auto& a : c.args) line += a + " ";
    EXPECT_EQ(r.rc, 2) << line << "\n" << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << line << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << line;
  }
  // A scenario file that is not one names the file and the field.
  std::ofstream(dir + "/bad.json") << R"({"format": "drcmpc-scenario/1", "steps": "many"})";
  const Ran r = run(
      {t::clientBinary(), "drive", "--scenario", dir + "/bad.json", "--via", "http", "--out", out});
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("--scenario " + dir + "/bad.json"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

TEST(Drive, UnreachableServiceFailsNamingWhereAndWritesNoLog) {
  const std::string dir =
      fs::temp_directory_path() / ("drcmpc-drive-down-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string out = dir + "/x.jsonl";
  // Nothing listens on port 1 of loopback.
  const Ran h = run(driveArgs({"--via", "http", "--http", "http://127.0.0.1:1", "--out", out}));
  EXPECT_EQ(h.rc, 3) << h.err;
  EXPECT_NE(h.err.find("http://127.0.0.1:1"), std::string::npos) << h.err;
  EXPECT_FALSE(fs::exists(out));
  // No service on this DDS domain (tests use 100..199).
  const Ran d = run(driveArgs({"--via", "dds", "--domain", "231", "--profile", kProfile,
                               "--timeout-ms", "500", "--out", out}));
  EXPECT_EQ(d.rc, 3) << d.err;
  EXPECT_NE(d.err.find("no drcmpc-service on DDS domain 231"), std::string::npos) << d.err;
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

// A front that answers the first `busy_first` plan requests (or all, if negative) with the
// service's 503 busy and passes the others to the real service.
class BusyFront {
 public:
  BusyFront(const std::string& service_url, int busy_first)
      : busy_first_(busy_first), service_(service_url) {
    server_.Get("/v1/health", [](const httplib::Request&, httplib::Response& res) {
      res.set_content(R"({"status":"ok"})", "application/json");
    });
    server_.Post("/v1/plan", [this](const httplib::Request& req, httplib::Response& res) {
      const int n = ++posts_;
      if (busy_first_ < 0 || n <= busy_first_) {
        res.status = 503;
        res.set_header("Retry-After", "1");
        res.set_content(R"({"error":{"code":"busy","message":"all workers are busy","field":""}})",
                        "application/json");
        return;
      }
      std::lock_guard<std::mutex> lock(service_mutex_);
      const auto r = service_.post("/v1/plan", req.body);
      res.status = r.status;
      res.set_content(r.body, "application/json");
    });
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
  }
  ~BusyFront() {
    server_.stop();
    thread_.join();
  }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  int posts() const { return posts_; }

 private:
  int busy_first_;
  std::atomic<int> posts_{0};
  std::mutex service_mutex_;
  HttpClient service_;
  httplib::Server server_;
  int port_ = 0;
  std::thread thread_;
};

TEST(Drive, BusyServiceIsAskedAgainThenGivenUpOnClearly) {
  t::ServiceProcess svc;
  svc.start();
  const std::string out = svc.dir() + "/drive.jsonl";
  {
    BusyFront front(svc.url(), 2);
    const Ran d = run(driveArgs({"--via", "http", "--http", front.url(), "--steps", "3",
                                 "--client-id", "drive-busy", "--out", out}));
    ASSERT_EQ(d.rc, 0) << d.out << d.err;
    EXPECT_EQ(front.posts(), 3 + 2);  // step 0 asked three times
    expectEpisodeLog(records(out), 3, "nmpc", "neutral");
    EXPECT_EQ(linesOf(serviceLog(svc.url()), "drive-busy").size(), 3u);
  }
  fs::remove(out);
  {
    BusyFront front(svc.url(), -1);
    const Ran d =
        run(driveArgs({"--via", "http", "--http", front.url(), "--steps", "3", "--out", out}));
    EXPECT_EQ(d.rc, 3) << d.err;
    EXPECT_NE(d.err.find("step 0: the service at " + front.url() + " stayed busy (6 tries"),
              std::string::npos)
        << d.err;
    EXPECT_NE(d.err.find("no log written"), std::string::npos) << d.err;
    EXPECT_EQ(front.posts(), 6);
    EXPECT_FALSE(fs::exists(out));
  }
  EXPECT_EQ(svc.stop(), 0);
}
