#pragma once
// Command-line parsing of drcmpc-client: "--name value" options, flags and positionals. Errors
// go through usage(), which names the option and exits 2.
#include <map>
#include <string>
#include <vector>

namespace drcmpc::clients {

struct Args {
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;  // flags are stored with the value "1"
  bool has(const std::string& k) const { return options.count(k) > 0; }
  std::string get(const std::string& k, const std::string& fallback = "") const {
    auto it = options.find(k);
    return it == options.end() ? fallback : it->second;
  }
};

// Prints "drcmpc-client: why" and the help hint to stderr, exits 2.
[[noreturn]] void usage(const std::string& why);

// argv[2..]: options in `valued` take a value, those in `flags` do not; anything else starting
// with "--" is a usage error.
Args parse(int argc, char** argv, const std::vector<std::string>& valued,
           const std::vector<std::string>& flags);

// A whole number of at most 9 digits, or usage() naming `what`.
int number(const std::string& what, const std::string& s);

// The DDS profile file: --profile, else $DRCMPC_DDS_PROFILE, else ./config/dds/loopback.xml,
// else the source tree's.
std::string ddsProfile(const Args& a);

}  // namespace drcmpc::clients
