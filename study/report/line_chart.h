#pragma once
// A line chart with points (solve time against N_s): series of (x, y) points joined in x order,
// optional log axes.
#include <string>
#include <utility>
#include <vector>

namespace drcmpc {

struct LineSeries {
  std::string label;
  std::vector<std::pair<double, double>> points;
};

struct LineChartSpec {
  std::string title, x_label, y_label;
  std::vector<LineSeries> series;
  bool log_x = false, log_y = false;
};

std::string lineChartSvg(const LineChartSpec& spec, bool standalone);

}  // namespace drcmpc
