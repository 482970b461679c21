#pragma once
// Command-line parsing shared by the drcmpc subcommands: "--name value" options and positionals.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/planner/planner_config.h"
#include "core/predict/fitted_ckme.h"

namespace drcmpc::cli {

struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;
  std::vector<std::string> flags;  // options without a value
  bool has(const std::string& name) const { return options.count(name) > 0; }
  bool flag(const std::string& name) const;
  std::string get(const std::string& name, const std::string& fallback = "") const;
};

// Prints "drcmpc: why" and the help hint to stderr, exits 2.
[[noreturn]] void usage(const std::string& why);

// Options in `valued` take a value, those in `flags` do not; anything else is a usage error.
Args parse(int argc, char** argv, int from, const std::vector<std::string>& valued,
           const std::vector<std::string>& flags = {});

// A whole number in [0, max], or usage() naming the option (std::stoi would accept "8x").
unsigned long long countOption(const Args& a, const char* name, unsigned long long fallback,
                               unsigned long long max);
// A finite number, or usage() naming the option.
double numberOption(const Args& a, const char* name, double fallback);

// --config PLANNER.json, or the defaults.
PlannerConfig configFrom(const Args& a);
// --model MODEL.json (a file), or with --store DIR a model NAME[@VERSION] of that store (its
// active version by default), as a fitted CKME; null without --model.
std::shared_ptr<const FittedCkme> modelFrom(const Args& a, const PlannerConfig& c);

}  // namespace drcmpc::cli
