// The versioned model store: round trips, the ACTIVE pointer and its fallback rule, refusals that
// write nothing, publishes killed at each stage in a child process, and concurrent publishers in
// threads and in processes.
#include "io/model_store.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "io/model_json.h"
#include "trainer/fixture_model.h"

namespace drcmpc::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Small enough to keep the suite fast; still a real model (8 steps, 4 samples each).
const CkmeModel& fixture() {
  static const CkmeModel m = makeFixtureModel(FixtureOptions{.episodes = 6, .samples = 4});
  return m;
}

// A second, different model, so that a test can tell versions apart by content.
const CkmeModel& otherFixture() {
  static const CkmeModel m =
      makeFixtureModel(FixtureOptions{.episodes = 6, .samples = 4, .seed = 11});
  return m;
}

// What the store should give back for m published as name/version: m with the store's name and
// version. JSON equality compares every double exactly, so this is a bit-for-bit check.
json expectedJson(CkmeModel m, const std::string& name, int version) {
  m.name = name;
  m.version = version;
  return toJson(m);
}

// "kind field" of the StoreError that f throws ("<none>" if none, "<other>" for another type).
template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const StoreError& e) {
    return std::string(toString(e.kind())) + " " + e.field();
  } catch (...) {
    return "<other>";
  }
  return "<none>";
}

template <class F>
std::string messageOf(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "<none>";
}

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "drcmpc-store-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void overwrite(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << text;
}

// Every file under root with its contents: "nothing written" means this does not change.
std::map<std::string, std::string> snapshot(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    files[fs::relative(e.path(), root).string()] = e.is_regular_file() ? slurp(e.path()) : "<dir>";
  return files;
}

std::vector<std::string> filesIn(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

bool hasTemporary(const fs::path& dir) {
  for (const std::string& f : filesIn(dir))
    if (isAtomicTemporary(f)) return true;
  return false;
}

std::vector<int> versionNumbers(const ModelStore& store, const std::string& name) {
  std::vector<int> out;
  for (const ModelVersion& v : store.versions(name)) out.push_back(v.version);
  return out;
}

// Publishes in a child process whose hook raises SIGKILL at `stage`, and waits for it to die
// there. The parent's store object is not shared: the child builds its own, as a second process
// would.
void publishKilledAt(const fs::path& root, PublishStage stage, const std::string& name,
                     const CkmeModel& model, const std::string& data = "") {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0) << "fork failed";
  if (pid == 0) {
    try {
      ModelStore store(root);
      store.setPublishHook([stage](PublishStage s) {
        if (s == stage) ::raise(SIGKILL);
      });
      store.publish(name, model, data);
    } catch (...) {
      ::_exit(2);
    }
    ::_exit(1);  // the hook never fired
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << "child did not die at the hook (wait status " << status << ")";
}

TEST(ModelStore, PublishAndLoadRoundTrip) {
  TempDir dir;
  ModelStore store(dir.path() / "models");  // created on demand
  EXPECT_TRUE(fs::is_directory(dir.path() / "models"));
  EXPECT_TRUE(store.names().empty());
  EXPECT_FALSE(store.has("fixture"));

  const std::string data = "{\"t\": 0, \"ego\": [0, 0.5]}\n{\"t\": 1, \"ego\": [1, 0.5]}\n";
  CkmeModel named = fixture();
  named.name = "something-else";  // the store's name wins
  named.version = 41;             // and so does its numbering
  EXPECT_EQ(store.publish("fixture", named, data), 1);
  EXPECT_EQ(store.publish("fixture", otherFixture()), 2);

  EXPECT_EQ(store.names(), std::vector<std::string>{"fixture"});
  EXPECT_TRUE(store.has("fixture"));
  EXPECT_EQ(store.activeVersion("fixture"), 2);
  const ActiveState state = store.activeState("fixture");
  EXPECT_TRUE(state.from_pointer);
  EXPECT_EQ(state.problem, "");
  EXPECT_EQ(slurp(store.root() / "fixture" / "ACTIVE"), "2\n");

  const std::vector<ModelVersion> versions = store.versions("fixture");
  ASSERT_EQ(versions.size(), 2u);
  EXPECT_EQ(versions[0].version, 1);
  EXPECT_FALSE(versions[0].active);
  EXPECT_EQ(versions[0].path, (store.root() / "fixture" / "v000001.json").string());
  EXPECT_EQ(versions[0].size_bytes, static_cast<std::int64_t>(fs::file_size(versions[0].path)));
  EXPECT_EQ(versions[0].data_path, (store.root() / "fixture" / "v000001.data.jsonl").string());
  EXPECT_EQ(versions[0].data_size_bytes, static_cast<std::int64_t>(data.size()));
  EXPECT_EQ(versions[1].version, 2);
  EXPECT_TRUE(versions[1].active);
  EXPECT_EQ(versions[1].data_path, "");

  // Default: the active version; an explicit version gives that one.
  EXPECT_EQ(toJson(store.load("fixture")), expectedJson(otherFixture(), "fixture", 2));
  EXPECT_EQ(toJson(store.load("fixture", 1)), expectedJson(fixture(), "fixture", 1));
  EXPECT_EQ(store.readModelText("fixture", 1),
            expectedJson(fixture(), "fixture", 1).dump(1) + "\n");
  EXPECT_EQ(store.readData("fixture", 1), data);
  EXPECT_EQ(store.readData("fixture", 2), "");

  // The files are ordinary model files (docs/model-format.md).
  EXPECT_EQ(toJson(loadModelFile(versions[0].path)), expectedJson(fixture(), "fixture", 1));
  // Nothing but versions, ACTIVE and the lock is left in the model's directory.
  EXPECT_EQ(filesIn(store.root() / "fixture"),
            (std::vector<std::string>{".lock", "ACTIVE", "v000001.data.jsonl", "v000001.json",
                                      "v000002.json"}));
}

TEST(ModelStore, UnknownModelsAndVersionsAreNotFound) {
  TempDir dir;
  ModelStore store(dir.path());
  EXPECT_EQ(errorOf([&] { store.versions("nope"); }), "not_found name");
  EXPECT_EQ(errorOf([&] { store.activeVersion("nope"); }), "not_found name");
  EXPECT_EQ(errorOf([&] { store.load("nope"); }), "not_found name");
  EXPECT_EQ(errorOf([&] { store.load("nope", 1); }), "not_found name");
  store.publish("m", fixture());
  EXPECT_EQ(errorOf([&] { store.load("m", 2); }), "not_found version");
  EXPECT_EQ(errorOf([&] { store.load("m", 0); }), "not_found version");
  EXPECT_EQ(errorOf([&] { store.readModelText("m", -3); }), "not_found version");
  EXPECT_EQ(errorOf([&] { store.readData("m", 9); }), "not_found version");
}

TEST(ModelStore, PublishWithoutActivatingKeepsTheActiveVersion) {
  TempDir dir;
  ModelStore store(dir.path());
  store.publish("m", fixture());
  EXPECT_EQ(store.publish("m", otherFixture(), "", /*activate=*/false), 2);
  EXPECT_EQ(store.activeVersion("m"), 1);
  EXPECT_EQ(store.load("m").version, 1);
  EXPECT_EQ(toJson(store.load("m", 2)), expectedJson(otherFixture(), "m", 2));
}

TEST(ModelStore, ActivateSwitchesAndRefusesUnknownVersions) {
  TempDir dir;
  ModelStore store(dir.path());
  store.publish("m", fixture());
  store.publish("m", otherFixture());
  store.activate("m", 1);
  EXPECT_EQ(store.activeVersion("m"), 1);
  EXPECT_EQ(toJson(store.load("m")), expectedJson(fixture(), "m", 1));

  EXPECT_EQ(errorOf([&] { store.activate("m", 3); }), "not_found version");
  EXPECT_EQ(errorOf([&] { store.activate("m", 0); }), "not_found version");
  EXPECT_EQ(errorOf([&] { store.activate("other", 1); }), "not_found name");
  EXPECT_EQ(store.activeVersion("m"), 1);  // refusals leave ACTIVE alone
  EXPECT_FALSE(fs::exists(store.root() / "other"));
  store.activate("m", 2);
  EXPECT_EQ(store.activeVersion("m"), 2);
}

TEST(ModelStore, BadNamesAreRefusedAndNothingIsWritten) {
  TempDir dir;
  ModelStore store(dir.path());
  const std::string longest(64, 'a');
  for (const std::string& ok : {std::string("a"), std::string("Model_1.2-b"), longest})
    EXPECT_EQ(errorOf([&] { ModelStore::validateName(ok); }), "<none>") << ok;
  for (const std::string& bad : {std::string(""), std::string(".hidden"), std::string(".."),
                                 std::string("a/b"), std::string("../escape"), std::string("a b"),
                                 std::string("caf\xc3\xa9"), std::string("a\nb"), longest + "a"}) {
    SCOPED_TRACE("name '" + bad + "'");
    EXPECT_EQ(errorOf([&] { ModelStore::validateName(bad); }), "invalid name");
    EXPECT_EQ(errorOf([&] { store.publish(bad, fixture()); }), "invalid name");
    EXPECT_EQ(errorOf([&] { store.load(bad); }), "invalid name");
    EXPECT_EQ(errorOf([&] { store.has(bad); }), "invalid name");
    EXPECT_EQ(errorOf([&] { store.activate(bad, 1); }), "invalid name");
  }
  EXPECT_TRUE(fs::is_empty(dir.path()));
  EXPECT_EQ(messageOf([] { ModelStore::validateName("a/b"); }),
            "name: may hold only A-Z a-z 0-9 _ . - (got 'a/b')");
}

TEST(ModelStore, InvalidModelOrDataIsRefusedAndNothingIsWritten) {
  TempDir dir;
  ModelStore store(dir.path());
  // A fresh name: not even its directory appears.
  CkmeModel nan = fixture();
  nan.steps[2].Z(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(errorOf([&] { store.publish("fresh", nan); }), "invalid steps[2].Z");
  EXPECT_TRUE(fs::is_empty(dir.path()));

  // An existing model: no file changes, ACTIVE included.
  store.publish("m", fixture());
  const auto before = snapshot(dir.path());
  EXPECT_EQ(errorOf([&] { store.publish("m", nan); }), "invalid steps[2].Z");
  CkmeModel m = fixture();
  m.lambda = 0.0;
  EXPECT_EQ(errorOf([&] { store.publish("m", m); }), "invalid lambda");
  m = fixture();
  m.steps[4].input_length_scale = -1.0;
  EXPECT_EQ(errorOf([&] { store.publish("m", m); }), "invalid steps[4].input_length_scale");
  m = fixture();
  m.steps.pop_back();  // 7 steps for horizon 8
  EXPECT_EQ(errorOf([&] { store.publish("m", m); }), "invalid steps");
  m = fixture();
  m.steps[1].Z.conservativeResize(Eigen::NoChange, m.steps[1].Z.cols() + 1);
  EXPECT_EQ(errorOf([&] { store.publish("m", m); }), "invalid steps[1].Z");
  m = fixture();
  m.metadata_json = "{not json";
  EXPECT_EQ(errorOf([&] { store.publish("m", m); }), "invalid metadata");
  EXPECT_EQ(errorOf([&] { store.publish("m", fixture(), "{\"t\": 0}\n{\"t\": 1\n"); }),
            "invalid data_jsonl");
  EXPECT_NE(
      messageOf([&] { store.publish("m", fixture(), "{\"t\": 0}\n\n{\"t\": 1\n"); }).find("line 3"),
      std::string::npos);
  EXPECT_EQ(snapshot(dir.path()), before);
  EXPECT_EQ(versionNumbers(store, "m"), std::vector<int>{1});
  // Blank lines are not data errors.
  EXPECT_EQ(store.publish("m", fixture(), "{\"t\": 0}\n\n  \n{\"t\": 1}"), 2);
}

TEST(ModelStore, CorruptedModelFileNamesTheFileAndFieldAndKeepsActive) {
  TempDir dir;
  ModelStore store(dir.path());
  store.publish("m", fixture());
  store.publish("m", otherFixture());
  const fs::path v2 = store.root() / "m" / "v000002.json";

  json j = json::parse(slurp(v2));
  j["steps"][3]["output_length_scale"] = -0.5;
  overwrite(v2, j.dump());
  EXPECT_EQ(errorOf([&] { store.load("m"); }), "invalid steps[3].output_length_scale");
  const std::string message = messageOf([&] { store.load("m"); });
  EXPECT_EQ(message.rfind("steps[3].output_length_scale: ", 0), 0u) << message;
  EXPECT_NE(message.find(v2.string()), std::string::npos) << message;
  // ACTIVE still names version 2: the damage is reported, not hidden by serving version 1.
  EXPECT_EQ(store.activeVersion("m"), 2);
  EXPECT_EQ(slurp(store.root() / "m" / "ACTIVE"), "2\n");
  // activate() refuses a file that does not load, and leaves ACTIVE alone.
  store.activate("m", 1);
  EXPECT_EQ(errorOf([&] { store.activate("m", 2); }), "invalid steps[3].output_length_scale");
  EXPECT_EQ(store.activeVersion("m"), 1);

  j["steps"][0]["Z"][0][1] = "abc";
  overwrite(v2, j.dump());
  EXPECT_EQ(errorOf([&] { store.load("m", 2); }), "invalid steps[0].Z");
  j["format"] = "drcmpc-ckme/9";
  overwrite(v2, j.dump());
  EXPECT_EQ(errorOf([&] { store.load("m", 2); }), "invalid format");
  overwrite(v2, j.dump().substr(0, 100));  // torn
  EXPECT_EQ(errorOf([&] { store.load("m", 2); }), "invalid model");
  EXPECT_NE(messageOf([&] { store.load("m", 2); }).find(v2.string()), std::string::npos);
  // The good version and the listing are unaffected.
  EXPECT_EQ(toJson(store.load("m")), expectedJson(fixture(), "m", 1));
  EXPECT_EQ(versionNumbers(store, "m"), (std::vector<int>{1, 2}));
}

TEST(ModelStore, UnusableActiveFallsBackToTheHighestVersionThatLoads) {
  TempDir dir;
  ModelStore store(dir.path());
  for (int i = 0; i < 3; ++i) store.publish("m", fixture());
  store.activate("m", 1);
  const fs::path active = store.root() / "m" / "ACTIVE";

  for (const std::string& junk : {std::string("garbage\n"), std::string(""), std::string("2x\n"),
                                  std::string("0\n"), std::string("9\n")}) {
    SCOPED_TRACE("ACTIVE '" + junk + "'");
    overwrite(active, junk);
    const ActiveState s = store.activeState("m");
    EXPECT_EQ(s.version, 3);
    EXPECT_FALSE(s.from_pointer);
    EXPECT_NE(s.problem.find(active.string()), std::string::npos) << s.problem;
    EXPECT_EQ(store.load("m").version, 3);
    EXPECT_TRUE(store.versions("m")[2].active);
  }
  fs::remove(active);
  EXPECT_NE(store.activeState("m").problem.find("is missing"), std::string::npos);
  // A broken highest version is skipped by the fallback.
  overwrite(store.root() / "m" / "v000003.json", "{}");
  EXPECT_EQ(store.activeVersion("m"), 2);
  // Nothing loads: an error, but the versions can still be listed (none active) and replaced.
  overwrite(store.root() / "m" / "v000002.json", "{}");
  overwrite(store.root() / "m" / "v000001.json", "[");
  EXPECT_EQ(errorOf([&] { store.activeVersion("m"); }), "invalid ACTIVE");
  const std::vector<ModelVersion> versions = store.versions("m");
  ASSERT_EQ(versions.size(), 3u);
  for (const ModelVersion& v : versions) EXPECT_FALSE(v.active);
  EXPECT_EQ(store.publish("m", fixture()), 4);
  EXPECT_EQ(store.activeState("m").from_pointer, true);
  EXPECT_EQ(store.load("m").version, 4);
}

TEST(ModelStore, PublishKilledBetweenWriteAndRenameKeepsTheOldVersionActive) {
  TempDir dir;
  ModelStore store(dir.path());
  store.publish("m", fixture(), "{\"v\": 1}\n");
  publishKilledAt(store.root(), PublishStage::TempWritten, "m", otherFixture(), "{\"v\": 2}\n");

  const fs::path model_dir = store.root() / "m";
  EXPECT_TRUE(hasTemporary(model_dir));                       // the crash left its temporary
  EXPECT_TRUE(fs::exists(model_dir / "v000002.data.jsonl"));  // and a data file without model
  EXPECT_EQ(versionNumbers(store, "m"), std::vector<int>{1});
  EXPECT_EQ(store.names(), std::vector<std::string>{"m"});
  EXPECT_EQ(store.activeVersion("m"), 1);
  EXPECT_TRUE(store.activeState("m").from_pointer);
  EXPECT_EQ(toJson(store.load("m")), expectedJson(fixture(), "m", 1));
  EXPECT_EQ(errorOf([&] { store.readData("m", 2); }), "not_found version");

  // The next publish works, reuses the number, removes the leftovers, and does not inherit the
  // dead publish's data.
  EXPECT_EQ(store.publish("m", otherFixture()), 2);
  EXPECT_FALSE(hasTemporary(model_dir));
  EXPECT_EQ(store.readData("m", 2), "");
  EXPECT_EQ(store.activeVersion("m"), 2);
  EXPECT_EQ(toJson(store.load("m")), expectedJson(otherFixture(), "m", 2));
}

TEST(ModelStore, PublishKilledBeforeMovingActiveKeepsTheOldVersionActive) {
  TempDir dir;
  ModelStore store(dir.path());
  store.publish("m", fixture());
  publishKilledAt(store.root(), PublishStage::ActiveTempWritten, "m", otherFixture());

  const fs::path model_dir = store.root() / "m";
  EXPECT_TRUE(hasTemporary(model_dir));
  // Version 2 is complete but was never activated.
  EXPECT_EQ(versionNumbers(store, "m"), (std::vector<int>{1, 2}));
  EXPECT_TRUE(store.versions("m")[0].active);
  EXPECT_EQ(store.activeVersion("m"), 1);
  EXPECT_EQ(slurp(model_dir / "ACTIVE"), "1\n");
  EXPECT_EQ(toJson(store.load("m")), expectedJson(fixture(), "m", 1));
  EXPECT_EQ(toJson(store.load("m", 2)), expectedJson(otherFixture(), "m", 2));

  EXPECT_EQ(store.publish("m", fixture()), 3);
  EXPECT_FALSE(hasTemporary(model_dir));
  EXPECT_EQ(store.activeVersion("m"), 3);
}

TEST(ModelStore, PublishKilledAtTheOtherStagesLeavesAConsistentStore) {
  TempDir dir;
  ModelStore store(dir.path());
  store.publish("m", fixture());
  // Renamed: version 2 exists, ACTIVE still says 1.
  publishKilledAt(store.root(), PublishStage::Renamed, "m", otherFixture());
  EXPECT_EQ(versionNumbers(store, "m"), (std::vector<int>{1, 2}));
  EXPECT_EQ(store.activeVersion("m"), 1);
  // Activated: the publish was complete.
  publishKilledAt(store.root(), PublishStage::Activated, "m", otherFixture());
  EXPECT_EQ(versionNumbers(store, "m"), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(store.activeVersion("m"), 3);
  EXPECT_FALSE(hasTemporary(store.root() / "m"));
}

TEST(ModelStore, FirstPublishKilledLeavesNoModelOrAUsableOne) {
  TempDir dir;
  ModelStore store(dir.path());
  // Before the rename: the model does not exist yet, and its leftovers do not make it appear.
  publishKilledAt(store.root(), PublishStage::TempWritten, "fresh", fixture());
  EXPECT_TRUE(hasTemporary(store.root() / "fresh"));
  EXPECT_TRUE(store.names().empty());
  EXPECT_FALSE(store.has("fresh"));
  EXPECT_EQ(errorOf([&] { store.versions("fresh"); }), "not_found name");
  EXPECT_EQ(errorOf([&] { store.load("fresh"); }), "not_found name");
  // After the rename, before ACTIVE: version 1 exists and the missing ACTIVE falls back to it.
  publishKilledAt(store.root(), PublishStage::Renamed, "fresh", fixture());
  const ActiveState s = store.activeState("fresh");
  EXPECT_EQ(s.version, 1);
  EXPECT_FALSE(s.from_pointer);
  EXPECT_EQ(toJson(store.load("fresh")), expectedJson(fixture(), "fresh", 1));
}

// Sleeps between choosing the version number and making it visible, so that publishers that did
// not exclude each other would reliably pick the same number.
void widenTheRaceWindow(PublishStage stage) {
  if (stage == PublishStage::TempWritten) std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

TEST(ModelStore, ConcurrentPublishersInThreadsGetDistinctVersions) {
  TempDir dir;
  ModelStore store(dir.path());
  store.publish("m", fixture());
  store.setPublishHook(widenTheRaceWindow);
  constexpr int kThreads = 4, kEach = 3;
  std::vector<std::vector<int>> got(kThreads);
  std::atomic<bool> done{false};
  std::atomic<int> reader_failures{0}, reads{0}, publisher_failures{0};
  // A worker loading the active model all along, as the service's workers do.
  std::thread reader([&] {
    while (!done) {
      try {
        const CkmeModel m = store.load("m");
        if (m.version < 1 || m.steps.size() != 8u) ++reader_failures;
      } catch (...) {
        ++reader_failures;
      }
      ++reads;
    }
  });
  std::vector<std::thread> publishers;
  for (int t = 0; t < kThreads; ++t)
    publishers.emplace_back([&, t] {
      for (int k = 0; k < kEach; ++k) {
        try {
          got[t].push_back(store.publish("m", fixture()));
        } catch (const std::exception& e) {
          ++publisher_failures;
          ADD_FAILURE() << e.what();
        }
      }
    });
  for (std::thread& p : publishers) p.join();
  done = true;
  reader.join();

  ASSERT_EQ(publisher_failures, 0);
  std::set<int> all;
  for (const auto& g : got) all.insert(g.begin(), g.end());
  EXPECT_EQ(all.size(), static_cast<size_t>(kThreads * kEach));  // distinct
  EXPECT_EQ(*all.begin(), 2);
  EXPECT_EQ(*all.rbegin(), 1 + kThreads * kEach);  // and without gaps
  EXPECT_EQ(versionNumbers(store, "m").size(), static_cast<size_t>(1 + kThreads * kEach));
  // Publish-and-activate is one critical section, so the last version published is active.
  EXPECT_EQ(store.activeVersion("m"), 1 + kThreads * kEach);
  for (const ModelVersion& v : store.versions("m"))
    EXPECT_EQ(store.load("m", v.version).version, v.version);
  EXPECT_EQ(reader_failures, 0) << "of " << reads << " loads";
  EXPECT_FALSE(hasTemporary(store.root() / "m"));
}

TEST(ModelStore, ConcurrentPublishersInProcessesGetDistinctVersions) {
  TempDir dir;
  constexpr int kChildren = 2, kEach = 4;
  fixture(), otherFixture();  // built once here rather than in each child
  std::vector<pid_t> children;
  for (int c = 0; c < kChildren; ++c) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      try {
        ModelStore store(dir.path());
        store.setPublishHook(widenTheRaceWindow);
        for (int k = 0; k < kEach; ++k) store.publish("m", c == 0 ? fixture() : otherFixture());
      } catch (...) {
        ::_exit(2);
      }
      ::_exit(0);
    }
    children.push_back(pid);
  }
  for (pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "wait status " << status;
  }
  ModelStore store(dir.path());
  std::vector<int> expected(kChildren * kEach);
  for (int i = 0; i < kChildren * kEach; ++i) expected[i] = i + 1;
  EXPECT_EQ(versionNumbers(store, "m"), expected);
  EXPECT_EQ(store.activeVersion("m"), kChildren * kEach);
  for (int v : expected) EXPECT_EQ(store.load("m", v).version, v);
}

TEST(ModelStore, RootThatIsNotADirectoryIsAnIoError) {
  TempDir dir;
  overwrite(dir.path() / "file", "x");
  EXPECT_EQ(errorOf([&] { ModelStore store(dir.path() / "file"); }), "io root");
  EXPECT_EQ(errorOf([&] { ModelStore store(dir.path() / "file" / "below"); }), "io root");
}

TEST(ModelStore, StrayFilesAreNotVersions) {
  TempDir dir;
  ModelStore store(dir.path());
  store.publish("m", fixture());
  // Someone else's files beside the store's: not versions, not models.
  overwrite(store.root() / "m" / "v0000002.json", "{}");
  overwrite(store.root() / "m" / "v2.json", "{}");
  overwrite(store.root() / "m" / "notes.txt", "hello");
  fs::create_directory(store.root() / "empty");
  fs::create_directory(store.root() / ".hidden");
  overwrite(store.root() / "loose.json", "{}");
  EXPECT_EQ(versionNumbers(store, "m"), std::vector<int>{1});
  EXPECT_EQ(store.names(), std::vector<std::string>{"m"});
  EXPECT_EQ(store.publish("m", fixture()), 2);
}

}  // namespace
}  // namespace drcmpc::test
