// The one process pool (io/process_pool.h). forkMap: results in task order whatever the worker
// count, and failures reported, not lost. runInProcesses: each result streamed to the caller as
// it finishes, a dead worker's task reported failed and the worker replaced.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <map>
#include <set>

#include "io/process_pool.h"

namespace drcmpc {
namespace {

TEST(ForkPool, ResultsComeBackInTaskOrderFromSeveralProcesses) {
  auto task = [](int n) { return std::to_string(n * n) + ":" + std::to_string(::getpid()); };
  int calls = 0;
  const auto r = forkMap(9, 3, task, [&](int done, int total) {
    EXPECT_EQ(total, 9);
    EXPECT_EQ(done, ++calls);
  });
  ASSERT_EQ(r.size(), 9u);
  std::set<std::string> pids;
  for (int n = 0; n < 9; ++n) {
    EXPECT_EQ(r[n].substr(0, r[n].find(':')), std::to_string(n * n));
    pids.insert(r[n].substr(r[n].find(':') + 1));
  }
  EXPECT_EQ(pids.size(), 3u) << "three worker processes";
  EXPECT_EQ(pids.count(std::to_string(::getpid())), 0u) << "none of them this one";
  EXPECT_EQ(calls, 9);
}

TEST(ForkPool, LargeResultsArriveWhole) {
  const auto r = forkMap(4, 2, [](int n) { return std::string(300000 + n, 'a' + n); });
  for (int n = 0; n < 4; ++n) EXPECT_EQ(r[n], std::string(300000 + n, 'a' + n));
}

TEST(ForkPool, OneWorkerRunsInThisProcess) {
  const auto r = forkMap(2, 1, [](int) { return std::to_string(::getpid()); });
  EXPECT_EQ(r[0], std::to_string(::getpid()));
}

TEST(ForkPool, AThrowingTaskFailsTheMapWithItsMessage) {
  try {
    forkMap(6, 2, [](int n) -> std::string {
      if (n == 3) throw std::invalid_argument("bad episode");
      return "ok";
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("task 3: bad episode"), std::string::npos) << e.what();
  }
}

TEST(ForkPool, AWorkerKilledBySignalIsReported) {
  try {
    forkMap(4, 2, [](int n) -> std::string {
      if (n == 1) ::raise(SIGKILL);
      return "ok";
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("signal 9"), std::string::npos) << e.what();
  }
}

TEST(ProcessPool, EveryResultIsStreamedOnceAsItFinishes) {
  std::map<int, std::string> seen;
  runInProcesses(
      12, 3, [](int n) { return std::to_string(7 * n); },
      [&](int n, bool ok, const std::string& body) {
        EXPECT_TRUE(ok) << n;
        EXPECT_EQ(seen.count(n), 0u) << "task " << n << " reported twice";
        seen[n] = body;
      });
  ASSERT_EQ(seen.size(), 12u);
  for (int n = 0; n < 12; ++n) EXPECT_EQ(seen[n], std::to_string(7 * n));
}

TEST(ProcessPool, AFailureOrADeadWorkerFailsOnlyItsTaskAndTheRestStillRun) {
  std::map<int, std::pair<bool, std::string>> seen;
  runInProcesses(
      8, 2,
      [](int n) -> std::string {
        if (n == 2) throw std::invalid_argument("bad run");
        if (n == 5) ::raise(SIGKILL);
        return std::to_string(::getpid());
      },
      [&](int n, bool ok, const std::string& body) {
        seen[n] = {ok, body};
      });
  ASSERT_EQ(seen.size(), 8u);
  EXPECT_FALSE(seen[2].first);
  EXPECT_EQ(seen[2].second, "bad run");
  EXPECT_FALSE(seen[5].first);
  EXPECT_NE(seen[5].second.find("signal 9"), std::string::npos) << seen[5].second;
  for (int n : {0, 1, 3, 4, 6, 7}) EXPECT_TRUE(seen[n].first) << n << ": " << seen[n].second;
}

TEST(ProcessPool, FixedScheduleGivesTaskNToWorkerNModWorkers) {
  std::map<int, std::string> pid_of;
  runInProcesses(
      9, 3, [](int) { return std::to_string(::getpid()); },
      [&](int n, bool ok, const std::string& body) {
        ASSERT_TRUE(ok);
        pid_of[n] = body;
      },
      Schedule::Fixed);
  ASSERT_EQ(pid_of.size(), 9u);
  for (int n = 3; n < 9; ++n) EXPECT_EQ(pid_of[n], pid_of[n % 3]) << n;
  EXPECT_NE(pid_of[0], pid_of[1]);
  EXPECT_NE(pid_of[1], pid_of[2]);
}

TEST(ProcessPool, AThrowingCallbackStopsThePoolAndPropagates) {
  int calls = 0;
  EXPECT_THROW(runInProcesses(
                   6, 2, [](int n) { return std::to_string(n); },
                   [&](int, bool, const std::string&) {
                     ++calls;
                     throw std::runtime_error("enough");
                   }),
               std::runtime_error);
  EXPECT_EQ(calls, 1);
}

}  // namespace
}  // namespace drcmpc
