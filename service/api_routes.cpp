#include "service/api_routes.h"

namespace drcmpc::service {
namespace {

std::vector<std::string> segments(const std::string& p) {
  std::vector<std::string> out;
  std::size_t pos = 1;
  while (pos <= p.size()) {
    std::size_t slash = p.find('/', pos);
    if (slash == std::string::npos) slash = p.size();
    out.push_back(p.substr(pos, slash - pos));
    pos = slash + 1;
  }
  return out;
}

}  // namespace

bool matchesTemplate(const std::string& templ, const std::string& path) {
  if (path.empty() || path[0] != '/') return false;
  if (templ == "/") return path == "/";
  const auto t = segments(templ), p = segments(path);
  if (t.size() != p.size()) return false;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const bool param = !t[k].empty() && t[k].front() == '{' && t[k].back() == '}';
    if (param ? p[k].empty() : t[k] != p[k]) return false;
  }
  return true;
}

std::vector<std::string> methodsForPath(const std::string& path) {
  std::vector<std::string> out;
  for (const ApiRoute& r : kApiRoutes)
    if (matchesTemplate(r.path, path)) out.push_back(r.method);
  return out;
}

std::string routeLabel(const std::string& method, const std::string& path) {
  const std::string m = method == "HEAD" ? "GET" : method;
  for (const ApiRoute& r : kApiRoutes)
    if (m == r.method && matchesTemplate(r.path, path)) return r.path;
  for (const ApiRoute& r : kApiRoutes)
    if (matchesTemplate(r.path, path)) return r.path;  // a 405
  if (m == "GET" && path.rfind("/v1/", 0) != 0) return "static";
  return "unmatched";
}

std::string templateRegex(const std::string& templ) {
  std::string out;
  for (std::size_t k = 0; k < templ.size(); ++k) {
    if (templ[k] == '{') {
      k = templ.find('}', k);
      out += "([^/]+)";
    } else {
      if (templ[k] == '.') out += '\\';
      out += templ[k];
    }
  }
  return out;
}

}  // namespace drcmpc::service
