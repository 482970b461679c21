#include "cli/args.h"

#include "io/model_json.h"
#include "io/model_store.h"
#include "io/planner_config_json.h"

namespace drcmpc::cli {

PlannerConfig configFrom(const Args& a) {
  return a.has("--config") ? loadPlannerConfigFile(a.get("--config")) : PlannerConfig{};
}

std::shared_ptr<const FittedCkme> modelFrom(const Args& a, const PlannerConfig& c) {
  if (!a.has("--model")) {
    if (a.has("--store")) usage("--store needs --model NAME[@VERSION]");
    return nullptr;
  }
  const std::string ref = a.get("--model");
  if (!a.has("--store")) return std::make_shared<const FittedCkme>(loadModelFile(ref), c.features);
  // NAME or NAME@VERSION in the store.
  const size_t at = ref.find('@');
  std::optional<int> version;
  if (at != std::string::npos) {
    const std::string v = ref.substr(at + 1);
    if (v.empty() || v.size() > 9 || v.find_first_not_of("0123456789") != std::string::npos)
      usage("--model: version after '@' must be a whole number, got '" + v + "'");
    version = std::stoi(v);
  }
  ModelStore store(a.get("--store"));
  return std::make_shared<const FittedCkme>(store.load(ref.substr(0, at), version), c.features);
}

}  // namespace drcmpc::cli
