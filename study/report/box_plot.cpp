#include "study/report/box_plot.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/sim/episode.h"
#include "study/report/svg.h"

namespace drcmpc {

BoxStats boxStats(std::vector<double> v) {
  BoxStats b;
  b.n = static_cast<int>(v.size());
  if (v.empty()) return b;
  std::sort(v.begin(), v.end());
  b.q1 = quantile(v, 0.25);
  b.median = quantile(v, 0.5);
  b.q3 = quantile(v, 0.75);
  const double iqr = b.q3 - b.q1;
  const double lo = b.q1 - 1.5 * iqr, hi = b.q3 + 1.5 * iqr;
  b.whisker_lo = b.q1;
  b.whisker_hi = b.q3;
  for (double x : v) {
    if (x < lo || x > hi) {
      b.outliers.push_back(x);
      continue;
    }
    b.whisker_lo = std::min(b.whisker_lo, x);
    b.whisker_hi = std::max(b.whisker_hi, x);
  }
  return b;
}

std::string boxPlotSvg(const BoxPlotSpec& spec, bool standalone) {
  const double box_w = 14.0, box_gap = 5.0, group_gap = 26.0;
  const double left = 70.0, right = 20.0, top = 40.0;
  const size_t ns = std::max<size_t>(1, spec.series.size());
  const double group_w = static_cast<double>(ns) * (box_w + box_gap) + group_gap;
  const double plot_w = std::max(
      {420.0, static_cast<double>(spec.groups.size()) * group_w, 7.0 * spec.title.size() - left});
  const double legend_w = 150.0;
  const size_t legend_cols = std::max<size_t>(1, static_cast<size_t>((plot_w + left) / legend_w));
  const size_t legend_items = spec.series.size() + (spec.threshold ? 1 : 0);
  const size_t legend_rows = (legend_items + legend_cols - 1) / legend_cols;
  const double plot_h = 260.0, bottom = 50.0 + 18.0 * static_cast<double>(legend_rows);
  svg::Canvas c(left + plot_w + right, top + plot_h + bottom);

  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const BoxGroup& g : spec.groups)
    for (const auto& v : g.values)
      for (double x : v)
        if (!spec.log_y || x > 0.0) {
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
  if (spec.threshold) {
    lo = std::min(lo, *spec.threshold);
    hi = std::max(hi, *spec.threshold);
  }
  if (!std::isfinite(lo)) {  // nothing to draw: any axis will do
    lo = spec.log_y ? 1.0 : 0.0;
    hi = spec.log_y ? 10.0 : 1.0;
  }
  if (spec.log_y) {
    lo /= 1.3;
    hi *= 1.3;
  } else {
    const double pad = std::max(1e-6, 0.06 * (hi - lo));
    lo -= pad;
    hi += pad;
  }
  const svg::Scale y{lo, hi, top + plot_h, top, spec.log_y};

  c.text(left, 22, spec.title, {14, "start", "#222", 0, true});
  const svg::Style axis{"#444", "none", 1};
  const svg::Style grid{"#ddd", "none", 1};
  for (double t : svg::ticks(lo, hi, 6, spec.log_y)) {
    c.line(left, y(t), left + plot_w, y(t), grid);
    c.text(left - 6, y(t) + 4, svg::tickLabel(t), {11, "end"});
  }
  c.line(left, top, left, top + plot_h, axis);
  c.line(left, top + plot_h, left + plot_w, top + plot_h, axis);
  c.text(18, top + plot_h / 2, spec.y_label, {12, "middle", "#222", -90});

  // Groups share the plot's width; each group's boxes sit centred in its share.
  const double share = plot_w / static_cast<double>(std::max<size_t>(1, spec.groups.size()));
  const double cluster = static_cast<double>(ns) * (box_w + box_gap) - box_gap;
  for (size_t g = 0; g < spec.groups.size(); ++g) {
    const double gx = left + static_cast<double>(g) * share + (share - cluster) / 2;
    c.text(gx + cluster / 2, top + plot_h + 18, spec.groups[g].label, {12, "middle"});
    if (g > 0)
      c.line(left + static_cast<double>(g) * share, top, left + static_cast<double>(g) * share,
             top + plot_h, {"#eee", "none", 1});
    for (size_t s = 0; s < spec.groups[g].values.size(); ++s) {
      const auto& vals = spec.groups[g].values[s];
      if (vals.empty()) continue;
      std::vector<double> v;
      for (double x : vals)
        if (!spec.log_y || x > 0.0) v.push_back(x);
      const BoxStats b = boxStats(v);
      if (b.n == 0) continue;
      const double x0 = gx + static_cast<double>(s) * (box_w + box_gap), xm = x0 + box_w / 2;
      const std::string& col = svg::palette(s);
      const svg::Style edge{col, "none", 1.3};
      c.line(xm, y(b.whisker_lo), xm, y(b.q1), edge);
      c.line(xm, y(b.q3), xm, y(b.whisker_hi), edge);
      c.line(x0 + 3, y(b.whisker_lo), x0 + box_w - 3, y(b.whisker_lo), edge);
      c.line(x0 + 3, y(b.whisker_hi), x0 + box_w - 3, y(b.whisker_hi), edge);
      c.rect(x0, y(b.q3), box_w, y(b.q1) - y(b.q3), {col, col, 1.3, "", 0.35});
      c.title(spec.series[s] + " / " + spec.groups[g].label + ": n=" + std::to_string(b.n) +
              ", median " + svg::tickLabel(b.median) + ", IQR [" + svg::tickLabel(b.q1) + ", " +
              svg::tickLabel(b.q3) + "]");
      c.line(x0, y(b.median), x0 + box_w, y(b.median), {"#111", "none", 2});
      for (double o : b.outliers) c.circle(xm, y(o), 2.2, {col, "none", 1});
    }
  }
  if (spec.threshold) {  // its label goes in the legend, where no box can hide it
    c.line(left, y(*spec.threshold), left + plot_w, y(*spec.threshold),
           {"#c00", "none", 1.5, "6 4"});
  }
  for (size_t s = 0; s < spec.series.size(); ++s) {
    const double lx = 10.0 + static_cast<double>(s % legend_cols) * legend_w;
    const double ly = top + plot_h + 40 + 18.0 * static_cast<double>(s / legend_cols);
    c.rect(lx, ly - 10, 12, 12, {svg::palette(s), svg::palette(s), 1, "", 0.6});
    c.text(lx + 18, ly, spec.series[s], {12});
  }
  if (spec.threshold) {
    const size_t s = spec.series.size();
    const double lx = 10.0 + static_cast<double>(s % legend_cols) * legend_w;
    const double ly = top + plot_h + 40 + 18.0 * static_cast<double>(s / legend_cols);
    c.line(lx, ly - 4, lx + 14, ly - 4, {"#c00", "none", 1.5, "6 4"});
    c.text(lx + 18, ly, spec.threshold_label, {12, "start", "#c00"});
  }
  return c.str(standalone);
}

}  // namespace drcmpc
