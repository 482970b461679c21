#pragma once
// Box plots (Tukey): the box spans the quartiles (linear interpolation, core/sim/episode.h
// quantile), the line is the median, the whiskers reach the furthest values within 1.5 IQR of
// the box, and values beyond are drawn as dots. Groups (e.g. behaviours) along x, one box per
// series (e.g. planner setting) in each, coloured by series; an optional horizontal threshold
// (e.g. sqrt(d_safe)).
#include <optional>
#include <string>
#include <vector>

namespace drcmpc {

struct BoxStats {
  int n = 0;
  double q1 = 0.0, median = 0.0, q3 = 0.0;
  double whisker_lo = 0.0, whisker_hi = 0.0;
  std::vector<double> outliers;
};
BoxStats boxStats(std::vector<double> values);

struct BoxGroup {
  std::string label;
  std::vector<std::vector<double>> values;  // per series; empty: no box
};

struct BoxPlotSpec {
  std::string title;
  std::string y_label;
  std::vector<std::string> series;  // legend labels, one colour each
  std::vector<BoxGroup> groups;
  std::optional<double> threshold;
  std::string threshold_label;
  bool log_y = false;
};

// An SVG document (standalone: with the XML declaration).
std::string boxPlotSvg(const BoxPlotSpec& spec, bool standalone);

}  // namespace drcmpc
