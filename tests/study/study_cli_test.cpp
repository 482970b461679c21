// drcmpc study / study merge / report end to end, running the built binary as a child process:
// the smoke study with its report; a study killed with SIGKILL and resumed gives the summary
// of an uninterrupted one without redoing finished runs; shards merged give the unsharded
// summary; a malformed configuration is refused with the field named and nothing written.
//
// Solve times are measured, so they differ from one execution to the next: summaries are
// compared without the solve_ms fields (every other field is a function of the seed: a study
// has no solve deadline unless it asks for one, so no outcome depends on the machine's load).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <thread>

#include "io/json_read.h"

namespace drcmpc {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const std::string kSource = DRCMPC_SOURCE_DIR;

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Child {
  pid_t pid = -1;
  fs::path out, err;
};

Child spawn(const std::vector<std::string>& args, const fs::path& log_stem) {
  Child c;
  c.out = log_stem.string() + ".stdout";
  c.err = log_stem.string() + ".stderr";
  c.pid = fork();
  if (c.pid == 0) {
    std::vector<char*> argv;
    std::string bin = DRCMPC_BIN;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (!freopen(c.out.c_str(), "w", stdout) || !freopen(c.err.c_str(), "w", stderr)) _exit(127);
    execv(DRCMPC_BIN, argv.data());
    _exit(127);
  }
  return c;
}

int wait(const Child& c) {
  int status = 0;
  waitpid(c.pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

struct Result {
  int code = -1;
  std::string out, err;
};

Result run(const std::vector<std::string>& args, const fs::path& log_stem) {
  const Child c = spawn(args, log_stem);
  Result r;
  r.code = wait(c);
  r.out = readFile(c.out);
  r.err = readFile(c.err);
  return r;
}

// summary.json's rows without the measured solve times.
json deterministicRows(const fs::path& dir) {
  json rows = json_read::parseFile((dir / "summary.json").string()).at("rows");
  for (json& r : rows) r.erase("solve_ms");
  return rows;
}

size_t countLogs(const fs::path& dir) {
  size_t n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir / "runs", ec))
    if (e.path().extension() == ".jsonl") ++n;
  return n;
}

// The verdict report.md gives claim `id`: the last cell of its row "| id | ... | verdict |" (the
// claims table; the dial's rows start with their line's name instead).
std::string reportedVerdict(const std::string& md, const std::string& id) {
  const size_t at = md.find("\n| " + id + " | ");
  if (at == std::string::npos) return "missing";
  const std::string row = md.substr(at + 1, md.find('\n', at + 1) - at - 1);
  const size_t end = row.rfind(" |");
  const size_t begin = row.rfind("| ", end - 1);
  return row.substr(begin + 2, end - begin - 2);
}

// A study's claim verdicts recomputed from its summary.json rows with none of study/claims.cpp:
// a run's least distance against sqrt(d_safe_m2) of the scenario file (a violation below it by
// more than the simulator's 1e-6 m tolerance).
class RecomputedClaims {
 public:
  explicit RecomputedClaims(const json& rows) : rows_(rows) {}

  static double threshold(const std::string& scenario) {
    const json s = json_read::parseFile(kSource + "/config/scenarios/" + scenario + ".json");
    return std::sqrt(s.at("d_safe_m2").get<double>());
  }
  static constexpr double kTolerance = 1e-6;  // [m], core/sim/episode.h's kViolationTolerance
  // The least distance of the one nominal run of setting in scenario (NaN if there is none).
  double nominalDistance(const std::string& scenario, const std::string& setting) const {
    const json* r = nominalRow(scenario, setting);
    return r ? r->at("min_distance_any_m").get<double>() : std::nan("");
  }
  // 1a and 2a: the nominal NMPC run of the scenario violates.
  std::string nominalNmpcViolates(const std::string& scenario) const {
    return verdict(nominalDistance(scenario, "nmpc") < threshold(scenario) - kTolerance);
  }
  // 1c: the nominal DRCMPC run (at setting) keeps the distance, farther than NMPC's and CMPC's.
  std::string drcmpcKeepsTheLargestMargin(const std::string& scenario,
                                          const std::string& setting) const {
    const double dr = nominalDistance(scenario, setting);
    return verdict(dr >= threshold(scenario) - kTolerance &&
                   dr > nominalDistance(scenario, "nmpc") &&
                   dr > nominalDistance(scenario, "cmpc"));
  }
  // 2b: the nominal DRCMPC run (at setting) keeps the distance.
  std::string drcmpcKeepsTheDistance(const std::string& scenario,
                                     const std::string& setting) const {
    return verdict(nominalDistance(scenario, setting) >= threshold(scenario) - kTolerance);
  }
  // 1b: the nominal CMPC run keeps the distance, by less than `barely` [m].
  std::string cmpcBarelyAvoids(const std::string& scenario, double barely) const {
    const double d = nominalDistance(scenario, "cmpc"), th = threshold(scenario);
    return verdict(d >= th - kTolerance && d - th < barely);
  }
  // 1d: the nominal DRCMPC run (at setting) starts its lane change before NMPC's and CMPC's (a
  // run that never changes lane: +inf, so that two such runs are not "earlier").
  std::string drcmpcChangesLaneFirst(const std::string& scenario,
                                     const std::string& setting) const {
    const double dr = nominalLaneChange(scenario, setting);
    return verdict(dr < nominalLaneChange(scenario, "nmpc") &&
                   dr < nominalLaneChange(scenario, "cmpc"));
  }
  // 3b: in every scenario, the median of NMPC's Monte Carlo distances is within band of the
  // threshold.
  std::string nmpcMedianWithin(double band, const std::vector<std::string>& scenarios) const {
    bool all = true;
    for (const std::string& scenario : scenarios)
      all = all && std::abs(monteCarloMedian(scenario, "nmpc") - threshold(scenario)) <= band;
    return verdict(all);
  }
  // 3c: in every scenario, CMPC's Monte Carlo median is above the threshold and above NMPC's,
  // and at most `slightly` [m] above the threshold.
  std::string cmpcMedianSlightlyAbove(double slightly,
                                      const std::vector<std::string>& scenarios) const {
    bool all = true;
    for (const std::string& scenario : scenarios) {
      const double c = monteCarloMedian(scenario, "cmpc"), th = threshold(scenario);
      all = all && c > th && c > monteCarloMedian(scenario, "nmpc") && c - th <= slightly;
    }
    return verdict(all);
  }
  // 4: in every scenario of mmd.csv, the smallest different-behaviour MMD (biased estimate) is at
  // least `ratio` times the largest same-behaviour one. Read with its own CSV split: the file
  // has no quoted fields, and a quote fails the test rather than being misread.
  static std::string mmdFarApart(const fs::path& mmd_csv, double ratio) {
    std::ifstream in(mmd_csv);
    std::string line;
    EXPECT_TRUE(std::getline(in, line)) << mmd_csv;
    const auto split = [](const std::string& l) {
      std::vector<std::string> out(1);
      for (char ch : l) {
        if (ch == ',')
          out.emplace_back();
        else
          out.back().push_back(ch);
      }
      return out;
    };
    const std::vector<std::string> header = split(line);
    const auto column = [&](const std::string& name) {
      const auto at = std::find(header.begin(), header.end(), name);
      EXPECT_NE(at, header.end()) << "mmd.csv has no column " << name;
      return static_cast<size_t>(at - header.begin());
    };
    const size_t sc = column("scenario"), a = column("behavior_a"), b = column("behavior_b"),
                 v = column("mmd_biased");
    if (std::max({sc, a, b, v}) >= header.size()) return "mmd.csv: a column is missing";
    std::map<std::string, std::pair<double, double>> by_scenario;  // largest same, smallest cross
    while (std::getline(in, line)) {
      EXPECT_EQ(line.find('"'), std::string::npos) << "a quoted field in mmd.csv: " << line;
      const std::vector<std::string> f = split(line);
      if (f.size() != header.size()) {
        ADD_FAILURE() << "mmd.csv row with " << f.size() << " fields: " << line;
        continue;
      }
      auto& [same, cross] =
          by_scenario.try_emplace(f[sc], -1.0, std::numeric_limits<double>::infinity())
              .first->second;
      const double mmd = std::stod(f[v]);
      if (f[a] == f[b])
        same = std::max(same, mmd);
      else
        cross = std::min(cross, mmd);
    }
    // A scenario without both kinds of pair says nothing; none that says anything: not evaluated.
    bool all = true, any = false;
    for (const auto& [scenario, sc_pair] : by_scenario) {
      if (sc_pair.first < 0.0 || !std::isfinite(sc_pair.second)) continue;
      any = true;
      all = all && sc_pair.second >= ratio * sc_pair.first;
    }
    return any ? verdict(all) : "not evaluated";
  }

 private:
  static std::string verdict(bool holds) { return holds ? "holds" : "does not hold"; }
  // The one nominal (not failed) run of setting in scenario; null, and a failure, unless there is
  // exactly one.
  const json* nominalRow(const std::string& scenario, const std::string& setting) const {
    const json* found = nullptr;
    int n = 0;
    for (const json& r : rows_)
      if (r.at("nominal").get<bool>() && !r.at("failed").get<bool>() &&
          r.at("setting") == setting && r.at("scenario") == scenario) {
        found = &r;
        ++n;
      }
    EXPECT_EQ(n, 1) << scenario << " " << setting;
    return n == 1 ? found : nullptr;
  }
  // The nominal run's lane_change_t_s (null: it never changed lane, +inf).
  double nominalLaneChange(const std::string& scenario, const std::string& setting) const {
    const json* r = nominalRow(scenario, setting);
    if (!r) return std::nan("");
    const json& t = r->at("lane_change_t_s");
    return t.is_null() ? std::numeric_limits<double>::infinity() : t.get<double>();
  }
  // The median least distance of the setting's Monte Carlo (not nominal) runs, every behaviour.
  double monteCarloMedian(const std::string& scenario, const std::string& setting) const {
    std::vector<double> d;
    for (const json& r : rows_)
      if (!r.at("nominal").get<bool>() && !r.at("failed").get<bool>() &&
          r.at("setting") == setting && r.at("scenario") == scenario)
        d.push_back(r.at("min_distance_any_m").get<double>());
    EXPECT_FALSE(d.empty()) << scenario << " " << setting;
    if (d.empty()) return std::nan("");
    std::sort(d.begin(), d.end());
    const size_t n = d.size();
    return n % 2 ? d[n / 2] : 0.5 * (d[n / 2 - 1] + d[n / 2]);
  }
  const json& rows_;
};

fs::path scratch(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("drcmpc-study-test-" + std::to_string(getpid()) + "-" + name);
  fs::remove_all(p);
  return p;
}

// A small deterministic study: 2 planners x 2 behaviours x 4 runs + 2 nominal = 18 runs.
fs::path writeSmallStudy(const fs::path& dir) {
  fs::create_directories(dir);
  const json j = {{"format", "drcmpc-study/1"},
                  {"name", "resume"},
                  {"seed", 11},
                  {"runs", 4},
                  {"steps", 15},
                  {"scenarios",
                   {{{"label", "I"},
                     {"file", kSource + "/config/scenarios/scenario1.json"},
                     {"figure_behavior", "adversarial"},
                     {"randomize",
                      {{"obstacles",
                        {{{"px_m", {{"normal", {{"mean", 10}, {"std", 1}}}}},
                          {"v_mps", {{"normal", {{"mean", 1}, {"std", 0.5}}}, {"min", 0}}}}}}}}}}},
                  {"planners", {"nmpc", "cmpc"}},
                  {"behaviors", {"neutral", "adversarial"}},
                  {"model", {{"fixture", {{"samples", 8}}}}}};
  const fs::path file = dir / "resume.json";
  std::ofstream(file) << j.dump(2);
  return file;
}

class StudyCli : public ::testing::Test {
 protected:
  // The uninterrupted, unsharded reference run of the small study, made once.
  static void SetUpTestSuite() {
    base_ = scratch("base");
    config_ = writeSmallStudy(base_);
    reference_ = base_ / "reference";
    const Result r =
        run({"study", "--config", config_.string(), "--out", reference_.string(), "--jobs", "2"},
            base_ / "reference");
    ASSERT_EQ(r.code, 0) << r.out << r.err;
  }
  static void TearDownTestSuite() { fs::remove_all(base_); }

  static fs::path base_, config_, reference_;
};
fs::path StudyCli::base_, StudyCli::config_, StudyCli::reference_;

TEST_F(StudyCli, ReferenceRunWritesEveryOutput) {
  const json rows = deterministicRows(reference_);
  ASSERT_EQ(rows.size(), 18u);
  EXPECT_EQ(countLogs(reference_), 18u);
  for (const char* f : {"study.json", "summary.csv", "summary.json", "mmd.csv", "timing.json"})
    EXPECT_TRUE(fs::exists(reference_ / f)) << f;
  // One CSV line per run plus the header; the MMD table has 3 pairs of 2 behaviours.
  const std::string csv = readFile(reference_ / "summary.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 19);
  const std::string mmd = readFile(reference_ / "mmd.csv");
  EXPECT_EQ(std::count(mmd.begin(), mmd.end(), '\n'), 4);
  for (const json& r : rows) {
    EXPECT_FALSE(r["failed"].get<bool>()) << r["key"] << ": " << r["error"];
    EXPECT_EQ(r["steps"], 15);
    EXPECT_EQ(r["deadline_steps"], 0);
  }
}

TEST_F(StudyCli, KilledAndResumedStudyEqualsAnUninterruptedOne) {
  const fs::path dir = base_ / "killed";
  const Child c =
      spawn({"study", "--config", config_.string(), "--out", dir.string(), "--jobs", "1"},
            base_ / "killed");
  // Kill it (the whole process, no chance to clean up) once a few runs are logged.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (countLogs(dir) < 3 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(c.pid, SIGKILL);
  EXPECT_EQ(wait(c), 128 + SIGKILL);
  const size_t logged = countLogs(dir);
  ASSERT_GE(logged, 3u);
  ASSERT_LT(logged, 18u) << "the study finished before it was killed: nothing to resume";
  EXPECT_FALSE(fs::exists(dir / "summary.json")) << "a killed study writes no summary";
  std::map<std::string, ino_t> before;
  for (const auto& e : fs::directory_iterator(dir / "runs")) {
    struct stat st {};
    if (e.path().extension() == ".jsonl" && stat(e.path().c_str(), &st) == 0)
      before[e.path().filename().string()] = st.st_ino;
  }

  const Result r =
      run({"study", "--config", config_.string(), "--out", dir.string(), "--jobs", "2"},
          base_ / "resumed");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("kept from before"), std::string::npos) << r.err;
  EXPECT_EQ(deterministicRows(dir), deterministicRows(reference_));
  EXPECT_EQ(readFile(dir / "mmd.csv"), readFile(reference_ / "mmd.csv"));
  // The runs logged before the kill were kept, not redone (a rewrite is a new inode).
  for (const auto& [name, ino] : before) {
    struct stat st {};
    ASSERT_EQ(stat((dir / "runs" / name).c_str(), &st), 0) << name;
    EXPECT_EQ(st.st_ino, ino) << name << " was written again";
  }
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos)
        << "temporary left behind: " << e.path();
}

TEST_F(StudyCli, MergedShardsEqualTheUnshardedStudy) {
  std::vector<std::string> merge = {"study", "merge", (base_ / "merged").string()};
  for (int k = 1; k <= 3; ++k) {
    const fs::path dir = base_ / ("shard" + std::to_string(k));
    const Result r = run({"study", "--config", config_.string(), "--out", dir.string(), "--jobs",
                          "1", "--shard", std::to_string(k) + "/3"},
                         dir.string());
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    EXPECT_EQ(deterministicRows(dir).size(), 6u) << "a third of 18 runs";
    EXPECT_FALSE(fs::exists(dir / "mmd.csv")) << "a shard alone is not the whole study";
    merge.push_back(dir.string());
  }
  // Two shards are not enough.
  const Result part =
      run({"study", "merge", (base_ / "partial").string(), merge[3], merge[4]}, base_ / "partial");
  EXPECT_EQ(part.code, 1) << part.out << part.err;
  EXPECT_NE(part.out.find("6 runs missing"), std::string::npos) << part.out;

  const Result r = run(merge, base_ / "merge");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(deterministicRows(base_ / "merged"), deterministicRows(reference_));
  EXPECT_EQ(readFile(base_ / "merged" / "mmd.csv"), readFile(reference_ / "mmd.csv"));
  EXPECT_EQ(countLogs(base_ / "merged"), 18u);

  // A directory of another study is refused, naming the difference.
  json other = json_read::parseFile(config_.string());
  other["runs"] = 3;
  const fs::path other_config = base_ / "other.json";
  std::ofstream(other_config) << other.dump();
  const fs::path other_dir = base_ / "other";
  ASSERT_EQ(run({"study", "--config", other_config.string(), "--out", other_dir.string(), "--shard",
                 "1/100"},
                base_ / "other")
                .code,
            0);
  const Result mixed =
      run({"study", "merge", (base_ / "mixed").string(), merge[3], other_dir.string()},
          base_ / "mixed");
  EXPECT_EQ(mixed.code, 2);
  EXPECT_NE(mixed.err.find("study.runs"), std::string::npos) << mixed.err;
}

TEST_F(StudyCli, MalformedConfigurationIsRefusedAndWritesNothing) {
  json bad = json_read::parseFile(config_.string());
  bad["scenarios"][0]["randomize"]["obstacles"][0]["v_mps"]["normal"]["std"] = -0.5;
  const fs::path bad_config = base_ / "bad.json";
  std::ofstream(bad_config) << bad.dump();
  const fs::path out = base_ / "never";
  const Result r =
      run({"study", "--config", bad_config.string(), "--out", out.string()}, base_ / "bad");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("scenarios[0].randomize.obstacles[0].v_mps.normal.std"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out)) << "a refused configuration must not create its directory";

  // The same directory holding another study: refused, and left as it was.
  const std::string summary = readFile(reference_ / "summary.json");
  json other = json_read::parseFile(config_.string());
  other["steps"] = 14;
  std::ofstream(base_ / "steps.json") << other.dump();
  const Result again =
      run({"study", "--config", (base_ / "steps.json").string(), "--out", reference_.string()},
          base_ / "steps");
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.err.find("study.steps"), std::string::npos) << again.err;
  EXPECT_EQ(readFile(reference_ / "summary.json"), summary);

  const Result shard =
      run({"study", "--config", config_.string(), "--out", out.string(), "--shard", "4/3"},
          base_ / "shard");
  EXPECT_EQ(shard.code, 2);
  EXPECT_NE(shard.err.find("--shard"), std::string::npos) << shard.err;
  EXPECT_FALSE(fs::exists(out));
}

// The smoke study of CI, end to end: every figure, the claims table and the dial's in the report.
TEST(StudySmoke, SmokeStudyAndReportHaveEveryFigureAndTheClaims) {
  const fs::path dir = scratch("smoke");
  const Result r = run({"study", "--config", kSource + "/config/studies/smoke.json", "--out",
                        dir.string(), "--jobs", "2"},
                       dir.string());
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const Result rep = run({"report", dir.string()}, dir.string() + "-report");
  ASSERT_EQ(rep.code, 0) << rep.out << rep.err;
  const std::string html = readFile(dir / "report" / "index.html");
  const std::string md = readFile(dir / "report" / "report.md");
  for (const std::string id : {"traj-scenario1", "traj-scenario2", "mindist-scenario1-obstacle-1",
                               "mindist-scenario2-obstacle-1", "mindist-scenario2-obstacle-2",
                               "solvetime-scenario1", "solvetime-scenario2"}) {
    EXPECT_NE(html.find("<figure id=\"" + id + "\">\n<svg"), std::string::npos) << id;
    EXPECT_NE(md.find("](" + id + ".svg)"), std::string::npos) << id;
    const std::string svg = readFile(dir / "report" / (id + ".svg"));
    EXPECT_EQ(svg.rfind("<?xml", 0), 0u) << id;
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << id;
  }
  // The dial: a figure per scenario, behaviour and measure, with a line per dial line (the ns16
  // model's in Scenario I only).
  for (const std::string scenario : {"scenario1", "scenario2"})
    for (const char* behavior : {"neutral", "cooperative", "adversarial"})
      for (const char* measure : {"distance", "fallback"}) {
        const std::string id = std::string("dial-") + measure + "-" + scenario + "-" + behavior;
        EXPECT_NE(html.find("<figure id=\"" + id + "\">\n<svg"), std::string::npos) << id;
        const std::string svg = readFile(dir / "report" / (id + ".svg"));
        for (const char* line : {"samples, study model", "samples, study model, alpha0.2"})
          EXPECT_NE(svg.find(line), std::string::npos) << id << ": " << line;
        EXPECT_EQ(svg.find("model ns16") != std::string::npos, scenario == "scenario1") << id;
      }
  // The dial's claims: 3a and S per line, 1c, 6b and V at each of its two epsilons, each judged
  // but S (judged only when the planner's responses report a saturation radius).
  const size_t dial = html.find("<table id=\"dial-claims\">");
  ASSERT_NE(dial, std::string::npos);
  EXPECT_NE(md.find("## The dial: claims per setting"), std::string::npos);
  const std::string table = html.substr(dial, html.find("</table>", dial) - dial);
  int dial_rows = 0;
  for (size_t at = table.find("<tr><td>samples, "); at != std::string::npos;
       at = table.find("<tr><td>samples, ", at + 1)) {
    ++dial_rows;
    const std::string tr = table.substr(at, table.find("</tr>", at) - at);
    if (tr.find("class=\"na\"") != std::string::npos) {
      EXPECT_NE(tr.find("<td>S</td>"), std::string::npos) << "not evaluated: " << tr;
    }
  }
  EXPECT_EQ(dial_rows, 4 * (2 + 3 * 2));
  for (const char* line :
       {"dial samples, study model: 3a ", "dial samples, model ns16, alpha0.2: 3a "})
    EXPECT_NE(rep.out.find(line), std::string::npos) << line << "\n" << rep.out;
  // No N_s sweep in the smoke study: the report says where that is measured instead.
  EXPECT_NE(html.find("id=\"solvetime-ns-note\""), std::string::npos);
  EXPECT_NE(html.find("docs/benchmarks.md"), std::string::npos);
  // Self-contained: nothing loaded from anywhere (the only URL is the SVG namespace's name).
  for (const char* external : {"<script", "<link", "<img", " src=", "href=", "@import", "url("})
    EXPECT_EQ(html.find(external), std::string::npos) << external;
  // The claims table: every part of docs/problem.md section 8 with a computed verdict.
  const size_t claims = html.find("<table id=\"claims\">");
  ASSERT_NE(claims, std::string::npos);
  for (const char* id :
       {"1a", "1b", "1c", "1d", "2a", "2b", "3a", "3b", "3c", "4", "5a", "5b", "5c"}) {
    EXPECT_NE(html.find(std::string("<tr><td>") + id + "</td>", claims), std::string::npos) << id;
    EXPECT_NE(rep.out.find(std::string("\n") + id + " "), std::string::npos) << id;
  }
  EXPECT_NE(html.find("<table id=\"mmd\">"), std::string::npos);
  EXPECT_NE(md.find("## Claims"), std::string::npos);
  const json summary = json_read::parseFile((dir / "summary.json").string());
  EXPECT_TRUE(summary["complete"].get<bool>());
  // Verdicts, not only their presence: 1a-1d, 2a, 2b, 3b, 3c recomputed from the raw rows and 4
  // from mmd.csv (the figure's DRCMPC is the study's epsilon 0.1; the thresholds are the criteria
  // docs/study.md states: 0.3 m for "barely" and "slightly", 0.15 m for "hovers", a ratio of 10
  // for "far"). Some hold and some do not in this study, so a verdict flipped either way fails.
  // (Not recomputed here: 3a, the Spearman rule over groups; 5a-5c, solve times; 6a, 6b and the
  // dial's per-setting claims.)
  const RecomputedClaims recomputed(summary["rows"]);
  EXPECT_EQ(reportedVerdict(md, "1a"), recomputed.nominalNmpcViolates("scenario1"));
  EXPECT_EQ(reportedVerdict(md, "1c"),
            recomputed.drcmpcKeepsTheLargestMargin("scenario1", "drcmpc-e0.1"));
  EXPECT_EQ(reportedVerdict(md, "2a"), recomputed.nominalNmpcViolates("scenario2"));
  EXPECT_EQ(reportedVerdict(md, "2b"),
            recomputed.drcmpcKeepsTheDistance("scenario2", "drcmpc-e0.1"));
  EXPECT_EQ(reportedVerdict(md, "3b"),
            recomputed.nmpcMedianWithin(0.15, {"scenario1", "scenario2"}));
  EXPECT_EQ(reportedVerdict(md, "1b"), recomputed.cmpcBarelyAvoids("scenario1", 0.3));
  EXPECT_EQ(reportedVerdict(md, "1d"),
            recomputed.drcmpcChangesLaneFirst("scenario1", "drcmpc-e0.1"));
  EXPECT_EQ(reportedVerdict(md, "3c"),
            recomputed.cmpcMedianSlightlyAbove(0.3, {"scenario1", "scenario2"}));
  EXPECT_EQ(reportedVerdict(md, "4"), RecomputedClaims::mmdFarApart(dir / "mmd.csv", 10.0));
  std::cout << "claims recomputed:";
  for (const char* id : {"1a", "1b", "1c", "1d", "2a", "2b", "3b", "3c", "4"})
    std::cout << " " << id << " " << reportedVerdict(md, id) << ";";
  std::cout << "\n";
  // 2 x 3 settings x (3 behaviours x 2 runs + nominal), and the dial's cells that the main
  // sweep does not run: 3 of the study's model x 2 scenarios and 4 of ns16 in Scenario I, each
  // 3 behaviours x 1 run + nominal.
  EXPECT_EQ(summary["rows"].size(), 42u + 40u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace drcmpc
