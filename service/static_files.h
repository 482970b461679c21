#pragma once
// The dashboard's static files under "/". A URL path maps to a file only if it stays inside the
// dashboard folder after every symlink is resolved: ".." segments, hidden names, backslashes and
// NUL bytes are refused outright, and a symlink (or anything else) that leads out of the folder
// is treated as missing.
#include <filesystem>
#include <optional>
#include <string>

namespace drcmpc::service {

// The file to serve for url_path ("/" and ".../" mean index.html), or nullopt.
std::optional<std::filesystem::path> resolveStaticFile(const std::filesystem::path& root,
                                                       const std::string& url_path);
const char* contentTypeFor(const std::filesystem::path& file);

}  // namespace drcmpc::service
