#include "clients/client_args.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace drcmpc::clients {

void usage(const std::string& why) {
  std::fprintf(stderr, "drcmpc-client: %s\n(see drcmpc-client --help)\n", why.c_str());
  std::exit(2);
}

Args parse(int argc, char** argv, const std::vector<std::string>& valued,
           const std::vector<std::string>& flags) {
  Args a;
  for (int k = 2; k < argc; ++k) {
    const std::string s = argv[k];
    if (s.rfind("--", 0) == 0) {
      if (std::find(flags.begin(), flags.end(), s) != flags.end()) {
        a.options.insert_or_assign(s, std::string(1, '1'));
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

int number(const std::string& what, const std::string& s) {
  if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos)
    usage(what + " must be a whole number, got '" + s + "'");
  return std::stoi(s);
}

std::string ddsProfile(const Args& a) {
  if (a.has("--profile")) return a.get("--profile");
  if (const char* env = std::getenv("DRCMPC_DDS_PROFILE")) return env;
  if (std::filesystem::exists("config/dds/loopback.xml")) return "config/dds/loopback.xml";
  return DRCMPC_SOURCE_DIR "/config/dds/loopback.xml";
}

}  // namespace drcmpc::clients
