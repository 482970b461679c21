#include "study/report/trajectory_figure.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "io/episode_log.h"
#include "io/json_read.h"
#include "study/report/svg.h"

namespace drcmpc {
namespace {

using nlohmann::json;

Eigen::Vector2d point(const json& j, const std::string& f) {
  if (!j.is_array() || j.size() < 2) throw FieldError(f, "must be an array [x, y, ...]");
  return {json_read::toNumber(j[0], f + "[0]"), json_read::toNumber(j[1], f + "[1]")};
}

}  // namespace

TrajectoryPanel trajectoryPanel(const std::vector<json>& records, std::string title) {
  TrajectoryPanel p;
  p.title = std::move(title);
  const std::vector<EpisodeTrajectories> t = trajectoriesFromRecords(records);
  if (t.size() != 1) throw FieldError("log", "must hold exactly one episode");
  for (size_t a = 0; a < t.front().states.size(); ++a) {
    std::vector<Eigen::Vector2d> path;
    for (const State& x : t.front().states[a]) path.push_back(x.head<2>());
    if (a == 0)
      p.ego = std::move(path);
    else
      p.obstacles.push_back(std::move(path));
  }
  std::vector<const json*> steps;
  for (const json& r : records) {
    if (r.value("record", "") == "header") {
      p.d_safe = r.value("d_safe_m2", p.d_safe);
      p.dt = r.value("dt_s", p.dt);
    }
    if (r.value("record", "") == "step") steps.push_back(&r);
  }
  double best = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < p.ego.size(); ++k)
    for (size_t o = 0; o < p.obstacles.size(); ++o)
      if (k < p.obstacles[o].size() && (p.ego[k] - p.obstacles[o][k]).norm() < best) {
        best = (p.ego[k] - p.obstacles[o][k]).norm();
        p.closest_k = static_cast<int>(k);
        p.closest_obstacle = o;
      }
  if (steps.empty()) return p;
  const int last = static_cast<int>(steps.size()) - 1;
  std::set<int> chosen = {0, std::clamp(p.closest_k - 5, 0, last), std::min(p.closest_k, last)};
  for (int k : chosen) {
    const json& resp = steps[static_cast<size_t>(k)]->at("response");
    const std::string f = "records.step[" + std::to_string(k) + "].response";
    TrajectorySnapshot s;
    s.k = k;
    for (size_t i = 0; i < resp.at("states").size(); ++i)
      s.ego_plan.push_back(point(resp["states"][i], f + ".states"));
    for (const json& o : resp.at("obstacles")) {
      std::vector<Eigen::Vector2d> pred;
      for (const json& q : o.at("predicted")) pred.push_back(point(q, f + ".obstacles.predicted"));
      s.predicted.push_back(std::move(pred));
    }
    p.snapshots.push_back(std::move(s));
  }
  return p;
}

std::string trajectoryFigureSvg(const std::string& title,
                                const std::vector<TrajectoryPanel>& panels, bool standalone) {
  const double left = 60.0, right = 20.0, top = 36.0, panel_h = 170.0, gap = 46.0;
  const double plot_w = 860.0;
  const double height = top + static_cast<double>(panels.size()) * (panel_h + gap) + 44.0;
  svg::Canvas c(left + plot_w + right, height);
  c.text(left, 22, title, {14, "start", "#222", 0, true});

  // x range: from the start to 30 m past the furthest closest approach (the rest of the
  // episode is open road).
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, x_max = -x_lo;
  for (const TrajectoryPanel& p : panels) {
    auto visit = [&](const std::vector<Eigen::Vector2d>& path) {
      for (const Eigen::Vector2d& q : path) {
        x_lo = std::min(x_lo, q[0]);
        x_max = std::max(x_max, q[0]);
      }
    };
    visit(p.ego);
    for (const auto& o : p.obstacles) visit(o);
    if (!p.ego.empty()) x_hi = std::max(x_hi, p.ego[static_cast<size_t>(p.closest_k)][0] + 30.0);
  }
  if (!std::isfinite(x_lo)) {  // no paths: any range will do
    x_lo = 0.0;
    x_max = 1.0;
  }
  // (+1.5 m: room for the sqrt(d_safe) circle of an obstacle at the end.)
  x_hi = std::min(std::isfinite(x_hi) ? x_hi : x_max, x_max + 1.5);
  x_lo = std::floor(x_lo - 2.0);
  x_hi = std::ceil(std::max(x_hi, x_lo + 10.0));
  const svg::Scale x{x_lo, x_hi, left, left + plot_w, false};
  const std::string ego_col = "#d62728", obs_col[] = {"#1f5fb4", "#17a0cf"};

  for (size_t n = 0; n < panels.size(); ++n) {
    const TrajectoryPanel& p = panels[n];
    const double y0 = top + static_cast<double>(n) * (panel_h + gap) + 18.0;
    // The road is y in [0, 2]; half a metre either side shows predictions that leave it.
    const svg::Scale y{-0.5, 2.5, y0 + panel_h, y0, false};
    auto shown = [&](const Eigen::Vector2d& q) {
      return q[0] >= x_lo && q[0] <= x_hi && q[1] >= -0.5 && q[1] <= 2.5;
    };
    auto pts = [&](const std::vector<Eigen::Vector2d>& path, size_t from = 0) {
      std::vector<std::pair<double, double>> v;
      for (size_t k = from; k < path.size(); ++k)
        if (shown(path[k])) v.push_back({x(path[k][0]), y(path[k][1])});
      return v;
    };
    c.text(left, y0 - 6, p.title, {12, "start", "#222", 0, true});
    c.rect(left, y(2.5), plot_w, y(-0.5) - y(2.5), {"#ccc", "none", 1});
    c.rect(left, y(2.0), plot_w, y(0.0) - y(2.0), {"#999", "#f4f4f4", 1});  // the road
    c.line(left, y(1.0), left + plot_w, y(1.0), {"#bbb", "none", 1.5, "10 8"});
    for (double t : {0.0, 0.5, 1.0, 1.5, 2.0})
      c.text(left - 6, y(t) + 4, svg::tickLabel(t), {10, "end"});
    for (double t : svg::ticks(x_lo, x_hi, 10, false)) {
      c.line(x(t), y(-0.5), x(t), y(-0.5) + 4, {"#444", "none", 1});
      c.text(x(t), y(-0.5) + 14, svg::tickLabel(t), {10, "middle"});
    }
    // Plans and predictions under the paths.
    for (const TrajectorySnapshot& s : p.snapshots) {
      c.polyline(pts(s.ego_plan), {ego_col, "none", 1.2, "4 3", 0.8});
      for (size_t o = 0; o < s.predicted.size(); ++o)
        for (const Eigen::Vector2d& q : s.predicted[o]) {
          if (!shown(q)) continue;
          const std::string& col = obs_col[o % 2];
          c.line(x(q[0]) - 3, y(q[1]) - 3, x(q[0]) + 3, y(q[1]) + 3, {col, "none", 1.2});
          c.line(x(q[0]) - 3, y(q[1]) + 3, x(q[0]) + 3, y(q[1]) - 3, {col, "none", 1.2});
        }
      if (!s.ego_plan.empty() && s.ego_plan[0][0] <= x_hi)
        c.text(x(s.ego_plan[0][0]), y(s.ego_plan[0][1]) - 7, "k=" + std::to_string(s.k),
               {9, "middle", ego_col});
    }
    for (size_t o = 0; o < p.obstacles.size(); ++o) {
      c.polyline(pts(p.obstacles[o]), {obs_col[o % 2], "none", 2.2});
      for (size_t k = 0; k < p.obstacles[o].size(); k += 10)
        if (p.obstacles[o][k][0] >= x_lo && p.obstacles[o][k][0] <= x_hi)
          c.circle(x(p.obstacles[o][k][0]), y(p.obstacles[o][k][1]), 2.5,
                   {obs_col[o % 2], obs_col[o % 2], 1});
    }
    c.polyline(pts(p.ego), {ego_col, "none", 2.2});
    for (size_t k = 0; k < p.ego.size(); k += 10)
      if (p.ego[k][0] >= x_lo && p.ego[k][0] <= x_hi)
        c.circle(x(p.ego[k][0]), y(p.ego[k][1]), 2.5, {ego_col, ego_col, 1});
    // The safety distance around the obstacle at the closest approach (an ellipse on screen:
    // the axes have different scales).
    if (p.closest_obstacle < p.obstacles.size() &&
        static_cast<size_t>(p.closest_k) < p.obstacles[p.closest_obstacle].size()) {
      const Eigen::Vector2d q = p.obstacles[p.closest_obstacle][static_cast<size_t>(p.closest_k)];
      const Eigen::Vector2d e = p.ego[static_cast<size_t>(p.closest_k)];
      const double r = std::sqrt(p.d_safe);
      if (q[0] >= x_lo && q[0] <= x_hi) {
        c.ellipse(x(q[0]), y(q[1]), std::abs(x(q[0] + r) - x(q[0])),
                  std::abs(y(q[1] + r) - y(q[1])), {"#c00", "none", 1.2, "3 2"});
        c.title("sqrt(d_safe) around the obstacle at the closest approach, t = " +
                svg::tickLabel(p.closest_k * p.dt) + " s");
        c.circle(x(e[0]), y(e[1]), 3.5, {ego_col, "white", 1.5});
      }
    }
  }
  const double ly = height - 26.0;
  c.line(left, ly - 4, left + 24, ly - 4, {ego_col, "none", 2.2});
  c.text(left + 30, ly, "ego (dots every 1 s)", {11});
  c.line(left + 170, ly - 4, left + 194, ly - 4, {obs_col[0], "none", 2.2});
  c.text(left + 200, ly, "obstacles", {11});
  c.line(left + 290, ly - 4, left + 314, ly - 4, {ego_col, "none", 1.2, "4 3"});
  c.text(left + 320, ly, "ego plan at step k", {11});
  c.text(left + 450, ly, "x  predicted obstacle positions at step k", {11});
  c.text(left, ly + 16,
         "dashed ellipse: sqrt(d_safe) around the obstacle at the closest approach (open circle: "
         "the ego then); x [m] along the road, y [m] across (axes scaled differently)",
         {11});
  return c.str(standalone);
}

}  // namespace drcmpc
