// The trainer on MPC-generated interaction (config/train/smoke.json): deterministic data,
// a CKME that beats constant velocity on held-out episodes, byte-identical model files for a
// seed, on-demand updates from episode logs, and bad configurations refused before any work.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/sim/simulator.h"
#include "io/fnv1a.h"
#include "io/scenario_json.h"
#include "test_fixtures.h"
#include "trainer/data_generation.h"
#include "trainer/model_update.h"

namespace drcmpc {
namespace {

namespace fs = std::filesystem;

std::string repo(const std::string& p) { return std::string(DRCMPC_SOURCE_DIR) + "/" + p; }

fs::path tempDir(const std::string& tag) {
  fs::path d =
      fs::temp_directory_path() / ("drcmpc-training-" + tag + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TrainConfig smoke() { return loadTrainConfigFile(repo("config/train/smoke.json")); }

// The project's one stable hash (io/fnv1a.h): the published FNV-1a 64 test vectors.
TEST(Fnv1a, PublishedVectors) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64Hex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(fnv1a64Hex("foobar"), "85944171f73967e8");
}

TEST(DataGeneration, SameSeedSameDataWhateverTheThreadCount) {
  DataGenerationOptions o;
  o.cases = smoke().cases;
  o.episodes = 4;
  o.steps = 15;
  o.seed = 9;
  o.threads = 1;
  const GeneratedData one = generateInteractionData(test::testConfig(), o);
  o.threads = 2;
  const GeneratedData two = generateInteractionData(test::testConfig(), o);
  ASSERT_EQ(one.episodes.size(), 4u);
  EXPECT_EQ(interactionDataJsonl(one.episodes), interactionDataJsonl(two.episodes));
  // Cases alternate: episode 1 is Case II with two obstacles.
  EXPECT_EQ(one.episodes[0].agent_ids.size(), 2u);
  EXPECT_EQ(one.episodes[1].agent_ids.size(), 3u);
  EXPECT_EQ(one.episodes[0].states[0].size(), 16u);  // 15 steps + the final state
  o.seed = 10;
  const GeneratedData other = generateInteractionData(test::testConfig(), o);
  EXPECT_NE(interactionDataJsonl(one.episodes), interactionDataJsonl(other.episodes));
}

TEST(Training, FittedCkmeBeatsConstantVelocityAndRandomSubsetsOnHeldOutEpisodes) {
  const TrainingOutcome t = trainModel(smoke());
  ASSERT_EQ(t.report.size(), 8u);
  double ckme = 0.0, cv = 0.0, random = 0.0;
  for (const StepFitReport& r : t.report) {
    ckme += r.mse_selected;
    cv += r.mse_constant_velocity;
    random += r.mse_random_median;
    EXPECT_TRUE(r.epsilon.has_value());
    EXPECT_GT(*r.epsilon, 0.0);
  }
  std::printf("held-out MSE summed over steps: CKME %.4f, random subsets %.4f, CV %.4f [m^2]\n",
              ckme, random, cv);
  EXPECT_LT(ckme, cv);
  EXPECT_LT(ckme, random);
  t.model.validate();
  const auto md = nlohmann::json::parse(t.model.metadata_json);
  EXPECT_EQ(md["seed"], 1);
  EXPECT_EQ(md["data"]["fnv1a64"], fnv1a64Hex(t.data_jsonl));
  EXPECT_EQ(md["steps"].size(), 8u);
  EXPECT_EQ(trainConfigFromJson(md["training"]).episodes, smoke().episodes);
}

TEST(Training, SameConfigurationAndSeedGiveAByteIdenticalModelFile) {
  ::setenv("SOURCE_DATE_EPOCH", "1700000000", 1);
  const fs::path a = tempDir("a"), b = tempDir("b");
  TrainConfig c = smoke();
  c.episodes = 6;
  c.threads = 2;
  c.fit.threads = 2;
  ModelStore sa(a), sb(b);
  trainAndPublish(sa, "m", c);
  c.threads = 1;  // the thread count must not matter
  c.fit.threads = 1;
  trainAndPublish(sb, "m", c);
  ::unsetenv("SOURCE_DATE_EPOCH");
  const std::string fa = readText(sa.versions("m").at(0).path);
  EXPECT_FALSE(fa.empty());
  EXPECT_EQ(fa, readText(sb.versions("m").at(0).path));
  EXPECT_EQ(sa.readData("m", 1), sb.readData("m", 1));
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(Training, UpdateFromAnEpisodeLogPublishesANewActiveVersion) {
  const fs::path dir = tempDir("update");
  ModelStore store(dir);
  TrainConfig c = smoke();
  c.episodes = 6;
  trainAndPublish(store, "m", c);
  // An episode the service could have logged: DRCMPC in Scenario I against a cooperative
  // obstacle, with the model just trained.
  auto model = std::make_shared<const FittedCkme>(store.load("m"));
  Simulator sim(test::testConfig(), model);
  SimulationOptions opt;
  opt.steps = 20;
  opt.behavior = ObstacleBehavior::Cooperative;
  const Episode e = sim.run(loadScenarioFile(repo("config/scenarios/scenario1.json")), {}, opt);
  const JsonLines log = parseJsonLines(episodeLogText(e), "episode");
  const PublishedModel p = updateModelWithEpisodes(store, "m", log.records);
  EXPECT_EQ(p.version, 2);
  EXPECT_EQ(store.activeVersion("m"), 2);
  EXPECT_EQ(p.outcome.data.size(), 7u);  // the 6 stored episodes and the new one
  const auto stored = trajectoriesFromRecords(parseJsonLines(store.readData("m", 2), "d").records);
  ASSERT_EQ(stored.size(), 7u);
  EXPECT_EQ(stored.back().states[1].size(), 21u);
  // Malformed records are refused and nothing is published.
  std::vector<nlohmann::json> bad = log.records;
  bad[3]["states"].erase("obstacle-1");
  EXPECT_THROW(updateModelWithEpisodes(store, "m", bad), FieldError);
  EXPECT_THROW(updateModelWithEpisodes(store, "nope", log.records), StoreError);
  EXPECT_EQ(store.versions("m").size(), 2u);
  fs::remove_all(dir);
}

TEST(Training, BadConfigurationsNameTheFieldAndWriteNothing) {
  const nlohmann::json good = nlohmann::json::parse(readText(repo("config/train/smoke.json")));
  auto fieldOf = [&](const std::string& pointer, const nlohmann::json& v) -> std::string {
    nlohmann::json j = good;
    j[nlohmann::json::json_pointer(pointer)] = v;
    try {
      trainConfigFromJson(j, repo("config/train"));
    } catch (const FieldError& e) {
      return e.field();
    }
    return "(accepted)";
  };
  EXPECT_EQ(fieldOf("/seed", 3), "(accepted)");
  EXPECT_EQ(fieldOf("/format", "x"), "format");
  EXPECT_EQ(fieldOf("/data/episodes", 1), "data.episodes");
  EXPECT_EQ(fieldOf("/data/cases", nlohmann::json::array()), "data.cases");
  EXPECT_EQ(fieldOf("/data/cases/0", "missing.json"), "data.cases[0].file");
  EXPECT_EQ(fieldOf("/fit/samples", 0), "fit.samples");
  EXPECT_EQ(fieldOf("/fit/input_length_scale", "guess"), "fit.input_length_scale");
  EXPECT_EQ(fieldOf("/model/output", "raw"), "model.output");
  EXPECT_EQ(fieldOf("/fit/epsilon/confidence", 1.5).rfind("fit.", 0), 0u);
  EXPECT_EQ(fieldOf("/fitt", 1), "fitt");
  const fs::path dir = tempDir("bad");
  ModelStore store(dir);
  EXPECT_THROW(trainAndPublish(store, "bad name!", smoke()), StoreError);
  EXPECT_TRUE(store.names().empty());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace drcmpc
