#pragma once
// The drcmpc command line: the one parser of io/command_line.h under the name "drcmpc", and the
// options every subcommand reads the same way (planner configuration, model).
#include <memory>
#include <string>
#include <vector>

#include "core/planner/planner_config.h"
#include "core/predict/fitted_ckme.h"
#include "io/command_line.h"

namespace drcmpc::cli {

using Args = CommandLine;

// Prints "drcmpc: why" and the help hint to stderr, exits 2.
[[noreturn]] inline void usage(const std::string& why) { usageError("drcmpc", why); }

// Options in `valued` take a value, those in `flags` do not; anything else is a usage error.
inline Args parse(int argc, char** argv, int from, const std::vector<std::string>& valued,
                  const std::vector<std::string>& flags = {}) {
  return parseCommandLine("drcmpc", argc, argv, from, valued, flags);
}

// --config PLANNER.json, or the defaults.
PlannerConfig configFrom(const Args& a);
// --model MODEL.json (a file), or with --store DIR a model NAME[@VERSION] of that store (its
// active version by default), as a fitted CKME; null without --model.
std::shared_ptr<const FittedCkme> modelFrom(const Args& a, const PlannerConfig& c);

}  // namespace drcmpc::cli
