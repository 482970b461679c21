// drcmpc-service measured from real clients (tests/service/service_process.h starts the real
// process, on loopback):
//   overhead    client-measured latency minus the response's solve_ms, one client sending NMPC
//               plans one after another, over HTTP (keep-alive) and over DDS
//   throughput  NMPC plans per second with 1 and with 2 workers, 4 concurrent HTTP clients
//   memory      resident set of the service and its worker processes over many requests
// Prints a table (Markdown) for docs/benchmarks.md. Not a test: nothing here is asserted.
//
//   build/bin/service_bench [--requests 2000] [--throughput-requests 2000]
//                           [--rss-requests 100000]
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "clients/dds_plan_client.h"
#include "clients/http_client.h"
#include "service_process.h"
#include "service_requests.h"
#include "wire/dds_convert.h"

using drcmpc::clients::DdsPlanClient;
using drcmpc::clients::HttpClient;
using nlohmann::json;
namespace t = drcmpc::test;
using Clock = std::chrono::steady_clock;

namespace {

// The NMPC request: Scenario I's ego moving along the road, obstacle 10 m ahead, so successive
// plans of one client warm-start each other (as a closed loop would).
json nmpcBody(int k, bool obstacle = true) {
  const double px = 0.05 * (k % 200);
  json b = {{"request_id", t::tag("bench-", k)},
            {"planner", "nmpc"},
            {"ego", {{"px", px}, {"py", 0.5}, {"theta", 0.0}, {"v", 10.0}}},
            {"obstacles", json::array()}};
  if (obstacle)
    b["obstacles"].push_back(
        {{"id", "obstacle-1"}, {"px", px + 10.0}, {"py", 0.5}, {"theta", 0.0}, {"v", 1.0}});
  return b;
}

struct Stats {
  double median = 0, p90 = 0, p99 = 0;
};
Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))]; };
  return {at(0.5), at(0.9), at(0.99)};
}

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

// CPU time [ms] (user + system) the process has used so far: the front end's cost per request
// is less sensitive to a busy machine than wall-clock latency.
double cpuMs(int pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string s;
  std::getline(stat, s);
  const auto close = s.rfind(')');
  std::istringstream rest(s.substr(close + 2));
  std::string field;
  double utime = 0, stime = 0;
  for (int k = 3; rest >> field; ++k) {  // fields 14 and 15: utime, stime in clock ticks
    if (k == 14) utime = std::stod(field);
    if (k == 15) {
      stime = std::stod(field);
      break;
    }
  }
  return 1000.0 * (utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

// Resident set [MiB] of pid and its direct children (the planner workers).
double rssMiB(int pid) {
  auto rssOf = [](const std::string& status_path) {
    std::ifstream in(status_path);
    std::string line;
    while (std::getline(in, line))
      if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
    return 0.0;
  };
  double total = rssOf("/proc/" + std::to_string(pid) + "/status");
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string s;
    std::getline(stat, s);
    const auto close = s.rfind(')');
    if (close == std::string::npos) continue;
    int ppid = 0;
    char state = 0;
    if (std::sscanf(s.c_str() + close + 2, "%c %d", &state, &ppid) == 2 && ppid == pid)
      total += rssOf((e.path() / "status").string());
  }
  return total;
}

void httpOverhead(int n) {
  t::ServiceOptions o;
  o.workers = 1;
  t::ServiceProcess svc(o);
  svc.start();
  HttpClient http(svc.url());
  std::vector<double> overhead, latency, solve;
  double cpu0 = 0;
  for (int k = -50; k < n; ++k) {  // the first 50 warm up connection and planners
    if (k == 0) cpu0 = cpuMs(svc.pid());
    const std::string body = nmpcBody(k + 50).dump();
    const auto t0 = Clock::now();
    const auto r = http.post("/v1/plan", body);
    const double total = ms(Clock::now() - t0);
    if (r.status != 200 || k < 0) continue;
    const double s = json::parse(r.body)["solve_ms"].get<double>();
    overhead.push_back(total - s);
    latency.push_back(total);
    solve.push_back(s);
  }
  const double cpu = (cpuMs(svc.pid()) - cpu0) / n;
  const Stats ov = stats(overhead), lat = stats(latency), so = stats(solve);
  std::printf("| HTTP | %zu | %.3f | %.3f | %.3f | %.2f | %.2f | %.3f |\n", overhead.size(),
              ov.median, ov.p90, ov.p99, lat.median, so.median, cpu);
}

void ddsOverhead(int n) {
  t::ServiceOptions o;
  o.workers = 1;
  o.dds = true;
  t::ServiceProcess svc(o);
  svc.start();
  DdsPlanClient client(svc.domain(), t::sourceDir() + "/config/dds/loopback.xml");
  if (!client.waitForService(std::chrono::seconds(20))) {
    std::printf("| DDS | no service matched |\n");
    return;
  }
  std::vector<double> overhead, latency, solve;
  double cpu0 = 0;
  for (int k = -50; k < n; ++k) {
    if (k == 0) cpu0 = cpuMs(svc.pid());
    const auto request = drcmpc::wireRequestFromJson(nmpcBody(k + 50)).request;
    const auto t0 = Clock::now();
    const auto r = client.plan(request, "", std::chrono::seconds(30));
    const double total = ms(Clock::now() - t0);
    if (!r || r->status() == "invalid" || r->status() == "busy" || k < 0) continue;
    overhead.push_back(total - r->solve_ms());
    latency.push_back(total);
    solve.push_back(r->solve_ms());
  }
  const double cpu = (cpuMs(svc.pid()) - cpu0) / n;
  const Stats ov = stats(overhead), lat = stats(latency), so = stats(solve);
  std::printf("| DDS%s | %zu | %.3f | %.3f | %.3f | %.2f | %.2f | %.3f |\n",
              client.filtered() ? "" : " (no content filter)", overhead.size(), ov.median, ov.p90,
              ov.p99, lat.median, so.median, cpu);
}

// Plans per second with `workers` workers and `clients` concurrent keep-alive clients; also
// samples the resident set every `rss_every` requests when rss is not null.
double throughput(int workers, int clients, int total, bool obstacle,
                  std::vector<std::pair<int, double>>* rss = nullptr, int rss_every = 0) {
  t::ServiceOptions o;
  o.workers = workers;
  t::ServiceProcess svc(o);
  svc.start();
  std::atomic<int> next{0}, done{0}, errors{0};
  auto run = [&](int c) {
    HttpClient http(svc.url());
    for (int k; (k = next++) < total;) {
      const auto r = http.post("/v1/plan", nmpcBody(k * clients + c, obstacle).dump());
      if (r.status != 200) ++errors;
      ++done;
    }
  };
  {  // warm-up: every worker builds and warm-starts its planners
    std::vector<std::thread> warm;
    for (int c = 0; c < clients; ++c)
      warm.emplace_back([&] {
        HttpClient http(svc.url());
        for (int k = 0; k < 20; ++k) http.post("/v1/plan", nmpcBody(k, obstacle).dump());
      });
    for (auto& th : warm) th.join();
  }
  const auto t0 = Clock::now();
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c) threads.emplace_back(run, c);
  if (rss) {
    for (int sampled = 0; done < total;) {
      if (done >= sampled) {
        rss->emplace_back(done.load(), rssMiB(svc.pid()));
        sampled += rss_every;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    rss->emplace_back(done.load(), rssMiB(svc.pid()));
  }
  for (auto& th : threads) th.join();
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (errors > 0) std::printf("(%d errors)\n", errors.load());
  svc.stop();
  return total / seconds;
}

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

}  // namespace

int main(int argc, char** argv) {
  int requests = 2000, tp_requests = 2000, rss_requests = 100000;
  for (int k = 1; k + 1 < argc; k += 2) {
    if (!std::strcmp(argv[k], "--requests")) requests = std::atoi(argv[k + 1]);
    if (!std::strcmp(argv[k], "--throughput-requests")) tp_requests = std::atoi(argv[k + 1]);
    if (!std::strcmp(argv[k], "--rss-requests")) rss_requests = std::atoi(argv[k + 1]);
  }
  std::printf("load average at start: %s\n", loadAverage().c_str());
  std::printf("### Client latency minus solve_ms (NMPC, one client, sequential) [ms]\n\n");
  std::printf(
      "| transport | requests | median | p90 | p99 | latency median | solve median | service "
      "CPU/request |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- |\n");
  std::fflush(stdout);
  httpOverhead(requests);
  std::fflush(stdout);
  ddsOverhead(requests);
  std::fflush(stdout);

  std::printf("\n### NMPC throughput, 4 concurrent HTTP clients, %d requests\n\n", tp_requests);
  std::printf("| workers | plans/s |\n| --- | --- |\n");
  const double one = throughput(1, 4, tp_requests, true);
  std::printf("| 1 | %.1f |\n", one);
  std::fflush(stdout);
  const double two = throughput(2, 4, tp_requests, true);
  std::printf("| 2 | %.1f |\n\nspeed-up 2 vs 1 workers: %.2fx\n", two, two / one);
  std::fflush(stdout);

  if (rss_requests > 0) {
    std::printf(
        "\n### Resident set of the service and its workers, %d NMPC requests (no obstacle), 2 "
        "workers, 4 clients\n\n",
        rss_requests);
    std::vector<std::pair<int, double>> rss;
    const double rate = throughput(2, 4, rss_requests, false, &rss, rss_requests / 10);
    std::printf("| requests done | RSS [MiB] |\n| --- | --- |\n");
    for (const auto& [n, mib] : rss) std::printf("| %d | %.1f |\n", n, mib);
    // Growth after warm-up: from the first sample past 10% of the run to the last.
    double first = 0;
    for (const auto& [n, mib] : rss)
      if (n >= rss_requests / 10) {
        first = mib;
        break;
      }
    std::printf("\nfrom %d%% to 100%% of the run: %+.1f%% (%.0f plans/s)\n", 10,
                100.0 * (rss.back().second - first) / first, rate);
  }
  std::printf("\nload average at the end: %s\n", loadAverage().c_str());
  return 0;
}
