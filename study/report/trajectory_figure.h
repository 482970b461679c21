#pragma once
// The paper's scenario figures (fig:scenario_1_visualization, fig:scenario_2_visualization): per
// planner, one panel of the road (x along, y across; the axes are scaled apart, the road is
// 2 m wide) with the actual paths of the ego (red) and the obstacles (blue), dots every second,
// and at chosen steps the ego's plan (dashed) and the obstacles' predicted positions (crosses)
// from the logged responses. The chosen steps are k = 0, k* - 5 and k*, with k* the step of
// closest approach; there the obstacle gets its sqrt(d_safe) circle.
#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace drcmpc {

struct TrajectorySnapshot {
  int k = 0;
  std::vector<Eigen::Vector2d> ego_plan;                // p(0..N)
  std::vector<std::vector<Eigen::Vector2d>> predicted;  // per obstacle p_obs(1..N)
};

struct TrajectoryPanel {
  std::string title;
  std::vector<Eigen::Vector2d> ego;                     // k = 0..steps
  std::vector<std::vector<Eigen::Vector2d>> obstacles;  // [obstacle][k]
  std::vector<TrajectorySnapshot> snapshots;
  int closest_k = 0;
  size_t closest_obstacle = 0;
  double d_safe = 0.5;  // [m^2]
  double dt = 0.1;      // [s]
};

// From one run's episode log. Throws FieldError when the log lacks what it needs.
TrajectoryPanel trajectoryPanel(const std::vector<nlohmann::json>& records, std::string title);

// Panels stacked, sharing the x range.
std::string trajectoryFigureSvg(const std::string& title,
                                const std::vector<TrajectoryPanel>& panels, bool standalone);

}  // namespace drcmpc
