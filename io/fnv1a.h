#pragma once
// FNV-1a, 64 bits: the project's one hash of a text, for what must be stable across runs,
// machines and builds (std::hash is not): a training data set's hash in a model's metadata,
// a model's digest in a study, the seed of a study run.
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace drcmpc {

inline std::uint64_t fnv1a64(std::string_view text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// As 16 lowercase hex digits.
inline std::string fnv1a64Hex(std::string_view text) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a64(text)));
  return buf;
}

}  // namespace drcmpc
