#include "cli/args.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "io/model_json.h"
#include "io/model_store.h"
#include "io/planner_config_json.h"

namespace drcmpc::cli {

bool Args::flag(const std::string& name) const {
  return std::find(flags.begin(), flags.end(), name) != flags.end();
}

std::string Args::get(const std::string& name, const std::string& fallback) const {
  auto it = options.find(name);
  return it == options.end() ? fallback : it->second;
}

void usage(const std::string& why) {
  std::fprintf(stderr, "drcmpc: %s\n(see drcmpc --help)\n", why.c_str());
  std::exit(2);
}

Args parse(int argc, char** argv, int from, const std::vector<std::string>& valued,
           const std::vector<std::string>& flags) {
  Args a;
  for (int k = from; k < argc; ++k) {
    const std::string s = argv[k];
    if (s.rfind("--", 0) == 0) {
      if (std::find(flags.begin(), flags.end(), s) != flags.end()) {
        a.flags.push_back(s);
        continue;
      }
      if (std::find(valued.begin(), valued.end(), s) == valued.end()) usage("unknown option " + s);
      if (k + 1 >= argc) usage(s + " needs a value");
      a.options[s] = argv[++k];
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

unsigned long long countOption(const Args& a, const char* name, unsigned long long fallback,
                               unsigned long long max) {
  auto s = a.options.find(name);
  if (s == a.options.end()) return fallback;
  if (s->second.empty() || s->second.size() > 18 ||
      s->second.find_first_not_of("0123456789") != std::string::npos ||
      std::stoull(s->second) > max)
    usage(std::string(name) + " must be a whole number <= " + std::to_string(max) + ", got '" +
          s->second + "'");
  return std::stoull(s->second);
}

double numberOption(const Args& a, const char* name, double fallback) {
  auto s = a.options.find(name);
  if (s == a.options.end()) return fallback;
  char* end = nullptr;
  const double v = std::strtod(s->second.c_str(), &end);
  if (s->second.empty() || *end != '\0' || !std::isfinite(v))
    usage(std::string(name) + " must be a finite number, got '" + s->second + "'");
  return v;
}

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
