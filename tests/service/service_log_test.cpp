// The response log on its own: one line per record, seq across restarts and rotation, torn
// lines skipped and reported, pages by seq.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "service/response_log.h"

using drcmpc::service::logFileName;
using drcmpc::service::ResponseLog;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::string tag(const std::string& prefix, int n) {
  std::string s = prefix;
  s += std::to_string(n);
  return s;
}

struct TempDir {
  std::string path;
  TempDir() {
    char t[] = "/tmp/drcmpc-log-test-XXXXXX";
    path = mkdtemp(t);
  }
  ~TempDir() { fs::remove_all(path); }
};

void append(ResponseLog& log, int k) {
  log.appendPlan("http", "c", json{{"name", "fixture"}, {"version", 1}},
                 json{{"request_id", tag("r", k)}}.dump(), json{{"status", "solved"}}.dump());
}

}  // namespace

TEST(ResponseLog, LinesCarryTheRecordSchemaAndIncreasingSeq) {
  TempDir d;
  ResponseLog log(d.path, 1 << 20);
  for (int k = 1; k <= 3; ++k) append(log, k);
  std::ifstream in(d.path + "/" + logFileName(1));
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    const json j = json::parse(line);
    ++n;
    EXPECT_EQ(j["record"], "plan");
    EXPECT_EQ(j["seq"], n);
    EXPECT_EQ(j["source"], "http");
    EXPECT_EQ(j["request"]["request_id"], tag("r", n));
    EXPECT_EQ(j["response"]["status"], "solved");
    EXPECT_EQ(j["time"].get<std::string>().back(), 'Z');
  }
  EXPECT_EQ(n, 3);
}

TEST(ResponseLog, SeqContinuesAcrossRestartsAndRotation) {
  TempDir d;
  {
    ResponseLog log(d.path, 4096);  // ~200 bytes a line: a new file every ~20 lines
    for (int k = 1; k <= 40; ++k) append(log, k);
  }
  ResponseLog log(d.path, 4096);
  EXPECT_EQ(log.lastSeq(), 40u);
  append(log, 41);
  const auto page = log.read(35, 100);
  ASSERT_EQ(page.records.size(), 6u);
  for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(page.records[k]["seq"], 36 + k);
  EXPECT_TRUE(page.problems.empty());
  int files = 0;
  for (const auto& e : fs::directory_iterator(d.path)) {
    files += e.path().extension() == ".jsonl";
    EXPECT_LE(fs::file_size(e.path()), 4096u) << e.path();
  }
  EXPECT_GE(files, 3);  // two of 40 lines before the restart, a new one after it
}

TEST(ResponseLog, ATornLastLineIsSkippedReportedAndSeqRecoveredBeforeIt) {
  TempDir d;
  {
    ResponseLog log(d.path, 1 << 20);
    for (int k = 1; k <= 5; ++k) append(log, k);
  }
  // A crash in the middle of a write: half a line, no newline.
  std::ofstream(d.path + "/" + logFileName(1), std::ios::app) << R"({"record":"plan","seq":6,"ti)";
  ResponseLog log(d.path, 1 << 20);
  EXPECT_EQ(log.lastSeq(), 5u);
  append(log, 6);
  const auto page = log.read(0, 100);
  ASSERT_EQ(page.records.size(), 6u);
  EXPECT_EQ(page.records.back()["seq"], 6);
  ASSERT_EQ(page.problems.size(), 1u);
  EXPECT_EQ(page.problems[0].reason, "torn");
  EXPECT_EQ(page.problems[0].file, logFileName(1));
}

TEST(ResponseLog, PagesFollowAfterAndLimit) {
  TempDir d;
  ResponseLog log(d.path, 1 << 20);
  for (int k = 1; k <= 200; ++k) append(log, k);
  auto page = log.read(0, 50);
  ASSERT_EQ(page.records.size(), 50u);
  EXPECT_EQ(page.records.front()["seq"], 1);
  page = log.read(150, 1000);
  ASSERT_EQ(page.records.size(), 50u);
  EXPECT_EQ(page.records.front()["seq"], 151);
  EXPECT_EQ(page.last_seq, 200u);
  EXPECT_TRUE(log.read(200, 10).records.empty());
}
