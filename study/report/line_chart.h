#pragma once
// A line chart with points (solve time against N_s, the dial's medians against epsilon): series
// of (x, y) points joined in x order, each optionally with a vertical bar (the run-to-run
// spread), optional log axes.
#include <string>
#include <utility>
#include <vector>

namespace drcmpc {

struct LineSeries {
  std::string label;
  std::vector<std::pair<double, double>> points;
  // Empty, or one (low, high) per point: a bar from low to high at the point's x.
  std::vector<std::pair<double, double>> spread;
};

struct LineChartSpec {
  std::string title, x_label, y_label;
  std::vector<LineSeries> series;
  bool log_x = false, log_y = false;
  std::string caption_x;  // optional: a note under the x label (e.g. what the bars are)
};

std::string lineChartSvg(const LineChartSpec& spec, bool standalone);

}  // namespace drcmpc
