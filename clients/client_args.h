#pragma once
// The drcmpc-client command line: the one parser of io/command_line.h under the name
// "drcmpc-client". Errors go through usage(), which names the option and exits 2.
#include <string>
#include <vector>

#include "io/command_line.h"

namespace drcmpc::clients {

using Args = CommandLine;

// Prints "drcmpc-client: why" and the help hint to stderr, exits 2.
[[noreturn]] inline void usage(const std::string& why) { usageError("drcmpc-client", why); }

// argv[2..]: options in `valued` take a value, those in `flags` do not; anything else starting
// with "--" is a usage error.
inline Args parse(int argc, char** argv, const std::vector<std::string>& valued,
                  const std::vector<std::string>& flags) {
  return parseCommandLine("drcmpc-client", argc, argv, 2, valued, flags);
}

// A whole number of at most 9 digits (an int), or usage() naming `what`.
inline int intNumber(const Args& a, const std::string& what, const std::string& text) {
  return static_cast<int>(wholeNumber(a, what, text, 999999999));
}

// The DDS profile file: --profile, else $DRCMPC_DDS_PROFILE, else ./config/dds/loopback.xml,
// else the source tree's.
std::string ddsProfile(const Args& a);

}  // namespace drcmpc::clients
