#include "study/report/line_chart.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "study/report/svg.h"

namespace drcmpc {

std::string lineChartSvg(const LineChartSpec& spec, bool standalone) {
  const double left = 70.0, right = 20.0, top = 40.0, plot_w = 520.0, plot_h = 260.0;
  const double bottom =
      (spec.caption_x.empty() ? 50.0 : 64.0) + 18.0 * static_cast<double>(spec.series.size());
  svg::Canvas c(left + plot_w + right, top + plot_h + bottom);
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const LineSeries& s : spec.series) {
    for (const auto& [x, y] : s.points) {
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
    for (const auto& [lo, hi] : s.spread) {
      y0 = std::min(y0, lo);
      y1 = std::max(y1, hi);
    }
  }
  if (!std::isfinite(x0)) {  // no points: any axes will do
    x0 = 1.0;
    x1 = 10.0;
    y0 = 1.0;
    y1 = 10.0;
  }
  if (spec.log_x) {
    x0 /= 1.2;
    x1 *= 1.2;
  } else {
    const double pad = std::max(1e-6, 0.05 * (x1 - x0));
    x0 -= pad;
    x1 += pad;
  }
  if (spec.log_y) {
    y0 /= 1.3;
    y1 *= 1.3;
  } else {
    y0 = std::min(0.0, y0);
    y1 += std::max(1e-6, 0.08 * (y1 - y0));
  }
  const svg::Scale x{x0, x1, left, left + plot_w, spec.log_x};
  const svg::Scale y{y0, y1, top + plot_h, top, spec.log_y};
  c.text(left, 22, spec.title, {14, "start", "#222", 0, true});
  for (double t : svg::ticks(y0, y1, 6, spec.log_y)) {
    c.line(left, y(t), left + plot_w, y(t), {"#ddd", "none", 1});
    c.text(left - 6, y(t) + 4, svg::tickLabel(t), {11, "end"});
  }
  for (double t : svg::ticks(x0, x1, 8, spec.log_x)) {
    c.line(x(t), top + plot_h, x(t), top + plot_h + 4, {"#444", "none", 1});
    c.text(x(t), top + plot_h + 17, svg::tickLabel(t), {11, "middle"});
  }
  c.line(left, top, left, top + plot_h, {"#444", "none", 1});
  c.line(left, top + plot_h, left + plot_w, top + plot_h, {"#444", "none", 1});
  c.text(left + plot_w / 2, top + plot_h + 34, spec.x_label, {12, "middle"});
  c.text(18, top + plot_h / 2, spec.y_label, {12, "middle", "#222", -90});
  if (!spec.caption_x.empty())
    c.text(left + plot_w / 2, top + plot_h + 48, spec.caption_x, {11, "middle", "#555"});
  const size_t n_series = spec.series.size();
  for (size_t s = 0; s < n_series; ++s) {
    const LineSeries& series = spec.series[s];
    std::vector<size_t> order(series.points.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return series.points[a] < series.points[b]; });
    std::vector<std::pair<double, double>> pts;
    for (size_t k : order) pts.push_back(series.points[k]);
    const std::string& col = svg::palette(s);
    // Series with bars are drawn a little apart in x, so that their bars do not hide each other.
    const double shift =
        n_series > 1 && !series.spread.empty()
            ? (static_cast<double>(s) - 0.5 * static_cast<double>(n_series - 1)) * 4.0
            : 0.0;
    std::vector<std::pair<double, double>> px;
    for (const auto& [a, b] : pts) px.push_back({x(a) + shift, y(b)});
    if (series.spread.size() == series.points.size())
      for (size_t k = 0; k < order.size(); ++k) {
        const auto& [lo, hi] = series.spread[order[k]];
        const double bx = px[k].first;
        c.line(bx, y(lo), bx, y(hi), {col, "none", 1.5});
        c.line(bx - 3, y(lo), bx + 3, y(lo), {col, "none", 1.5});
        c.line(bx - 3, y(hi), bx + 3, y(hi), {col, "none", 1.5});
      }
    c.polyline(px, {col, "none", 2});
    for (size_t k = 0; k < px.size(); ++k) {
      c.circle(px[k].first, px[k].second, 3.5, {col, col, 1});
      c.title(spec.series[s].label + ": " + svg::tickLabel(pts[k].first) + " -> " +
              svg::tickLabel(pts[k].second));
    }
    const double ly =
        top + plot_h + (spec.caption_x.empty() ? 56 : 70) + 18.0 * static_cast<double>(s);
    c.rect(left, ly - 10, 12, 12, {col, col, 1});
    c.text(left + 18, ly, spec.series[s].label, {12});
  }
  return c.str(standalone);
}

}  // namespace drcmpc
