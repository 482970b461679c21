#include "cli/dial_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace drcmpc {
namespace {

// Entry [o][i] of a per-obstacle table, or "-" when it is missing or not finite.
std::string cell(const std::vector<std::vector<double>>& table, size_t o, size_t i) {
  if (o >= table.size() || i >= table[o].size() || !std::isfinite(table[o][i])) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", table[o][i]);
  return text;
}

size_t steps(const std::vector<std::vector<double>>& table, size_t o) {
  return o < table.size() ? table[o].size() : 0;
}

}  // namespace

std::string dialTable(const PlanResponse& r) {
  if (r.saturation_radius.empty() && r.distance_to_distributions.empty()) return "";
  std::string out =
      "the dial's range per obstacle and step (saturation radius: larger epsilon "
      "changes nothing; distance to distributions: the radius that reaches one)\n";
  const size_t obstacles = std::max(r.saturation_radius.size(), r.distance_to_distributions.size());
  char line[160];
  for (size_t o = 0; o < obstacles; ++o) {
    const std::string id = o < r.obstacles.size() ? r.obstacles[o].id : std::to_string(o + 1);
    out += "obstacle " + id + "\n";
    std::snprintf(line, sizeof line, "  %4s  %18s  %26s\n", "step", "saturation_radius",
                  "distance_to_distributions");
    out += line;
    const size_t n = std::max(steps(r.saturation_radius, o), steps(r.distance_to_distributions, o));
    for (size_t i = 0; i < n; ++i) {
      std::snprintf(line, sizeof line, "  %4zu  %18s  %26s\n", i + 1,
                    cell(r.saturation_radius, o, i).c_str(),
                    cell(r.distance_to_distributions, o, i).c_str());
      out += line;
    }
  }
  return out;
}

}  // namespace drcmpc
