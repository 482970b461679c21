#include "service/static_files.h"

#include <map>

namespace drcmpc::service {
namespace fs = std::filesystem;

std::optional<fs::path> resolveStaticFile(const fs::path& root, const std::string& url_path) {
  if (url_path.empty() || url_path[0] != '/') return std::nullopt;
  if (url_path.find('\0') != std::string::npos || url_path.find('\\') != std::string::npos)
    return std::nullopt;
  fs::path rel;
  std::size_t pos = 1;
  while (pos <= url_path.size()) {
    std::size_t slash = url_path.find('/', pos);
    if (slash == std::string::npos) slash = url_path.size();
    const std::string seg = url_path.substr(pos, slash - pos);
    if (!seg.empty()) {
      if (seg[0] == '.') return std::nullopt;  // "..", "." and hidden files
      rel /= seg;
    }
    pos = slash + 1;
  }
  if (url_path.back() == '/') rel /= "index.html";
  std::error_code ec;
  const fs::path base = fs::canonical(root, ec);
  if (ec) return std::nullopt;
  const fs::path file = fs::canonical(base / rel, ec);
  if (ec || !fs::is_regular_file(file, ec)) return std::nullopt;
  // Inside base, comparing whole path components (so /srv/dash2 is not inside /srv/dash).
  auto b = base.begin(), f = file.begin();
  for (; b != base.end(); ++b, ++f)
    if (f == file.end() || *b != *f) return std::nullopt;
  return file;
}

const char* contentTypeFor(const fs::path& file) {
  static const std::map<std::string, const char*> types = {
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"},
      {".map", "application/json"},
      {".woff2", "font/woff2"},
  };
  auto it = types.find(file.extension().string());
  return it == types.end() ? "application/octet-stream" : it->second;
}

}  // namespace drcmpc::service
