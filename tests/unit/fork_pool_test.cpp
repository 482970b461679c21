// forkMap: results in task order whatever the worker count, and failures reported, not lost.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <set>

#include "io/fork_pool.h"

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

}  // namespace
}  // namespace drcmpc
