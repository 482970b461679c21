#pragma once
// The token of a service whose configuration sets none (drcmpc-service --token-file PATH, used
// by scripts/run.sh): without one, any local process, or a web page in a local browser, could
// train and activate models.
#include <string>

namespace drcmpc::service {

// The token stored in path; when path does not exist, a new random one (32 hex digits from
// /dev/urandom) written there readable by its owner only. Throws std::runtime_error when path
// cannot be read or written, or holds no usable token.
std::string loadOrCreateToken(const std::string& path);

}  // namespace drcmpc::service
