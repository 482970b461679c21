// drcmpc-service against hostile local clients (tests/service/service_process.h starts the real
// process, on loopback), the probes of docs/benchmarks.md "Hostile clients":
//   slow readers  16 connections with a 1 KB receive buffer each pipeline 4 x
//                 GET /v1/log?limit=1000 (about 300 records) and never read; meanwhile a normal
//                 client's health and plan latency (1 s timeout counts as a failure)
//   memory        resident set before, and after 5,000 mixed invalid requests (61 of them 1 MB
//                 bodies of empty arrays) from 16 clients followed by 10 s idle
//   FIFO files    16 training requests naming a FIFO at once: their answer time, and health
//   local users   a first user holds max_connections_per_peer idle connections from 127.0.0.1;
//                 a second user's health request from 127.0.0.1
// Prints a Markdown table. Not a test: nothing here is asserted.
//
//   build/bin/hostile_bench [--seconds 10]
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "hostile_client.h"
#include "service_process.h"
#include "service_requests.h"

using nlohmann::json;
namespace t = drcmpc::test;
using namespace drcmpc::test::hostile;

namespace {

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one, five;
  in >> one >> five;
  return one + " / " + five;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()))];
}

// A keep-alive client on a raw connection: each request's latency [ms], or the timeout (and a
// new connection) when no answer came within it.
class NormalClient {
 public:
  explicit NormalClient(int port) : port_(port) {}
  ~NormalClient() {
    if (fd_ >= 0) ::close(fd_);
  }
  double request(const std::string& method, const std::string& path, const std::string& body,
                 bool* ok) {
    if (fd_ < 0) fd_ = connectFrom("127.0.0.1", port_);
    std::string r = method + " " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n";
    if (!body.empty())
      r += "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
           "\r\n";
    r += "\r\n" + body;
    const auto start = Clock::now();
    const bool sent = sendAll(fd_, r);
    const std::string answer =
        sent ? readResponse(fd_, std::chrono::milliseconds(1000)) : std::string();
    const double ms = msSince(start);
    *ok = statusOf(answer) == 200;
    if (!*ok) {
      ::close(fd_);
      fd_ = -1;
    }
    return ms;
  }

 private:
  int port_;
  int fd_ = -1;
};

std::string planBody(int k) {
  return t::scenarioOneBody("nmpc", t::tag("hostile-bench-", k), 0.05 * (k % 200)).dump();
}

// n plans, one after another: records for /v1/log, or a warmed-up service.
void sendPlans(int port, int n) {
  NormalClient client(port);
  for (int k = 0; k < n; ++k) {
    bool ok = false;
    client.request("POST", "/v1/plan", planBody(k), &ok);
  }
}

struct Row {
  std::string probe, measured, must;
};

Row slowReaders(double seconds) {
  t::ServiceProcess svc;
  svc.start();
  sendPlans(svc.port(), 300);  // about 300 records: a page of /v1/log?limit=1000
  const long rss_before = rssKb(svc.pid());
  const std::size_t page_bytes =
      exchange("127.0.0.1", svc.port(),
               "GET /v1/log?limit=1000 HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n")
          .size();
  std::vector<int> readers;
  for (int k = 0; k < 16; ++k) {
    const int fd = connectFrom("127.0.0.1", svc.port(), 1024);
    std::string pipelined;
    for (int r = 0; r < 4; ++r)
      pipelined += "GET /v1/log?limit=1000 HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
    sendAll(fd, pipelined);
    readers.push_back(fd);
  }
  waitFor([&] { return metric("127.0.0.2", svc.port(), "drcmpc_http_connections_sending") >= 16; },
          std::chrono::seconds(10));
  const double sending = metric("127.0.0.2", svc.port(), "drcmpc_http_connections_sending");
  NormalClient normal(svc.port());
  std::vector<double> health, plan;
  int failed = 0, k = 0;
  const auto until = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < until) {
    bool ok = false;
    health.push_back(normal.request("GET", "/v1/health", "", &ok));
    failed += !ok;
    plan.push_back(normal.request("POST", "/v1/plan", planBody(k++), &ok));
    failed += !ok;
  }
  const long rss_during = rssKb(svc.pid());
  for (int fd : readers) ::close(fd);
  char text[400];
  std::snprintf(text, sizeof text,
                "health p99 %.1f ms (max %.1f), plan p99 %.1f ms (max %.1f), %d of %zu failed; "
                "%.0f responses of %.0f KB waiting for their readers; RSS %.1f -> %.1f MB",
                percentile(health, 0.99), percentile(health, 1.0), percentile(plan, 0.99),
                percentile(plan, 1.0), failed, health.size() + plan.size(), sending,
                page_bytes / 1024.0, rss_before / 1024.0, rss_during / 1024.0);
  return {
      "16 slow readers of /v1/log?limit=1000 (4 pipelined each): a normal client's health "
      "and plan latency",
      text, "p99 <= 100 ms throughout"};
}

Row memoryGivenBack() {
  t::ServiceProcess svc;
  svc.start();
  sendPlans(svc.port(), 20);
  const long before = rssKb(svc.pid());
  std::string big = R"({"planner": "nmpc", "request_id": "big", "obstacles": [)";
  for (int k = 0; k < 349000; ++k) big += "[],";
  big += "[]]}";
  const std::vector<std::string> small = {
      R"({"planner": "nmpc"})",
      R"({"planner": "nope", "ego": {"px": 0, "py": 0.5, "theta": 0, "v": 10}})",
      R"({"ego": {"px": 1e19, "py": 0.5, "theta": 0, "v": 10}, "planner": "nmpc"})",
      R"({"planner": )", R"({"planner": "nmpc", "planner": "cmpc"})"};
  std::atomic<int> next{0}, bigs{0}, refused{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < 16; ++c)
    clients.emplace_back([&] {
      NormalClient client(svc.port());
      for (int k; (k = next++) < 5000;) {
        // 61 of the 5,000 are 1 MB: every 82nd.
        const bool is_big = k % 82 == 0 && k / 82 < 61;
        bool ok = false;
        client.request("POST", "/v1/plan", is_big ? big : small[k % small.size()], &ok);
        bigs += is_big;
        refused += !ok;
      }
    });
  for (auto& th : clients) th.join();
  const long peak = rssKb(svc.pid());
  std::this_thread::sleep_for(std::chrono::seconds(10));  // the probe's idle time, by definition
  const long after = rssKb(svc.pid());
  char text[300];
  std::snprintf(text, sizeof text,
                "%.1f MB before, %.1f MB right after, %.1f MB after 10 s idle (%.2fx); %d of "
                "5000 refused, %d of 1 MB",
                before / 1024.0, peak / 1024.0, after / 1024.0,
                static_cast<double>(after) / static_cast<double>(before), refused.load(),
                bigs.load());
  return {"RSS after 5,000 mixed invalid requests with 61 of 1 MB, then idle 10 s", text,
          "<= 1.2x the RSS before"};
}

Row fifoTrainingFiles() {
  const std::string dir = "/tmp/hostile-bench-fifo-" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  ::mkfifo((dir + "/fifo.json").c_str(), 0600);
  t::ServiceOptions o;
  o.extra = {{"training_base_dir", dir}, {"training_files_dir", dir}};
  t::ServiceProcess svc(o);
  svc.start();
  json config = t::tinyTrainConfig();
  config["data"]["cases"] = {"fifo.json"};
  const std::string body = json{{"config", config}}.dump();
  std::vector<double> times(16, -1);
  std::atomic<int> refused{0};
  std::vector<std::thread> posts;
  for (int k = 0; k < 16; ++k)
    posts.emplace_back([&, k] {
      const auto start = Clock::now();
      const int fd = connectFrom("127.0.0.1", svc.port());
      sendAll(fd,
              "POST /v1/train HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
              "Content-Length: " +
                  std::to_string(body.size()) + "\r\n\r\n" + body);
      const std::string answer = readResponse(fd, std::chrono::milliseconds(5000));
      ::close(fd);
      times[static_cast<std::size_t>(k)] = msSince(start);
      refused += statusOf(answer) == 400;
    });
  NormalClient normal(svc.port());
  std::vector<double> health;
  int failed = 0;
  for (int k = 0; k < 20; ++k) {
    bool ok = false;
    health.push_back(normal.request("GET", "/v1/health", "", &ok));
    failed += !ok;
  }
  for (auto& th : posts) th.join();
  std::filesystem::remove_all(dir);
  char text[300];
  std::snprintf(text, sizeof text,
                "%d of 16 refused 400, slowest answer %.1f ms; health p99 %.1f ms, %d of 20 "
                "failed",
                refused.load(), percentile(times, 1.0), percentile(health, 0.99), failed);
  return {"16 FIFO training files at once", text, "refused at once, health unaffected"};
}

Row secondLocalUser() {
  t::ServiceProcess svc;
  svc.start();
  const int cap = 32;  // http.max_connections_per_peer's default
  std::vector<int> held;
  for (int k = 0; k < cap; ++k) held.push_back(connectFrom("127.0.0.1", svc.port()));
  waitFor([&] { return metric("127.0.0.2", svc.port(), "drcmpc_http_connections") >= cap + 1; },
          std::chrono::seconds(10));
  std::vector<double> times;
  int served = 0;
  for (int k = 0; k < 10; ++k) {
    NormalClient second(svc.port());
    bool ok = false;
    times.push_back(second.request("GET", "/v1/health", "", &ok));
    served += ok;
    // The first user reopens what was closed, as the probe's user did every 5 s.
    for (int& fd : held) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 0) > 0) {
        ::close(fd);
        fd = connectFrom("127.0.0.1", svc.port());
      }
    }
  }
  for (int fd : held) ::close(fd);
  char text[200];
  std::snprintf(text, sizeof text, "%d of 10 served 200, slowest %.1f ms", served,
                percentile(times, 1.0));
  return {"a second local user while the first holds max_connections_per_peer (32) idle", text,
          "served within 1 s"};
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 10;
  for (int k = 1; k + 1 < argc; ++k)
    if (std::strcmp(argv[k], "--seconds") == 0) seconds = std::atof(argv[++k]);
  const std::string load_start = loadAverage();
  std::vector<Row> rows;
  rows.push_back(slowReaders(seconds));
  rows.push_back(memoryGivenBack());
  rows.push_back(fifoTrainingFiles());
  rows.push_back(secondLocalUser());
  std::printf("load average (1 / 5 min): %s at start, %s at the end\n\n", load_start.c_str(),
              loadAverage().c_str());
  std::printf("| probe | measured | must |\n| --- | --- | --- |\n");
  for (const Row& r : rows)
    std::printf("| %s | %s | %s |\n", r.probe.c_str(), r.measured.c_str(), r.must.c_str());
  return 0;
}
