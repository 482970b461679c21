#include "clients/client_args.h"

#include <cstdlib>
#include <filesystem>

namespace drcmpc::clients {

std::string ddsProfile(const Args& a) {
  if (a.has("--profile")) return a.get("--profile");
  if (const char* env = std::getenv("DRCMPC_DDS_PROFILE")) return env;
  if (std::filesystem::exists("config/dds/loopback.xml")) return "config/dds/loopback.xml";
  return DRCMPC_SOURCE_DIR "/config/dds/loopback.xml";
}

}  // namespace drcmpc::clients
