#include "service/training_backend.h"

#include <chrono>
#include <set>
#include <thread>

#include "io/json_field_error.h"
#include "trainer/fixture_model.h"

namespace drcmpc::service {
namespace {

using nlohmann::json;

long long intField(const json& config, const char* key, long long fallback, long long lo,
                   long long hi) {
  auto it = config.find(key);
  if (it == config.end()) return fallback;
  if (!it->is_number_integer() || it->get<long long>() < lo || it->get<long long>() > hi)
    throw FieldError(std::string("config.") + key, "must be an integer in [" + std::to_string(lo) +
                                                       ", " + std::to_string(hi) + "]");
  return it->get<long long>();
}

class FixtureTrainingBackend final : public TrainingBackend {
 public:
  void checkConfig(const json& config) const override { options(config); }

  void checkRecords(const std::vector<json>&) const override {
    throw FieldError("records",
                     "training from episode-log records needs the trainer "
                     "(trainer/model_update.h), which this build does not have yet");
  }

  int trainAndPublish(ModelStore& store, const std::string& name, const json& config,
                      const JobProgress& progress) override {
    const auto [opt, hold_ms] = options(config);
    progress(0.05, "simulating episodes and fitting");
    CkmeModel model = makeFixtureModel(opt);
    using clock = std::chrono::steady_clock;
    const auto until = clock::now() + std::chrono::milliseconds(hold_ms);
    while (clock::now() < until) {
      const double left = std::chrono::duration<double, std::milli>(until - clock::now()).count();
      progress(0.1 + 0.8 * (1.0 - left / static_cast<double>(hold_ms)), "holding");
      std::this_thread::sleep_for(std::chrono::milliseconds(std::min<long long>(50, hold_ms)));
    }
    progress(0.95, "publishing");
    model.metadata_json = json{{"trainer", "fixture"}, {"config", config}}.dump();
    return store.publish(name, model, "", true);
  }

  int updateModelWithEpisodes(ModelStore&, const std::string&, const std::vector<json>& records,
                              const JobProgress&) override {
    checkRecords(records);
    return 0;
  }

 private:
  static std::pair<FixtureOptions, long long> options(const json& config) {
    if (!config.is_object()) throw FieldError("config", "must be an object");
    static const std::set<std::string> known = {"samples", "episodes", "seed", "hold_ms"};
    for (auto it = config.begin(); it != config.end(); ++it)
      if (!known.count(it.key()))
        throw FieldError("config." + it.key(), "is not a known training option");
    FixtureOptions opt;
    opt.samples = static_cast<int>(intField(config, "samples", opt.samples, 1, 2000));
    opt.episodes = static_cast<int>(intField(config, "episodes", opt.episodes, 1, 5000));
    opt.seed = static_cast<std::uint64_t>(
        intField(config, "seed", static_cast<long long>(opt.seed), 0, 1ll << 62));
    return {opt, intField(config, "hold_ms", 0, 0, 600000)};
  }
};

}  // namespace

std::unique_ptr<TrainingBackend> makeFixtureTrainingBackend() {
  return std::make_unique<FixtureTrainingBackend>();
}

}  // namespace drcmpc::service
