#pragma once
// The oracle's view of a planner's configuration: the values a plan's promise depends on, read
// from PlannerConfig's fields (no planner code runs).
#include "core/planner/planner_config.h"
#include "oracle.h"

namespace drcmpc::oracle {

inline OracleConfig oracleConfig(const PlannerConfig& p) {
  OracleConfig c;
  c.horizon = p.horizon;
  c.dt = p.model.dt;
  c.wheelbase = p.model.wheelbase;
  c.state_lo = p.state_bounds.lo;
  c.state_hi = p.state_bounds.hi;
  c.control_lo = p.control_bounds.lo;
  c.control_hi = p.control_bounds.hi;
  c.d_safe = p.d_safe;
  c.alpha = p.alpha;
  c.epsilon = p.epsilon;
  c.centre_distribution = p.dr_centre == DrCentre::Distribution;
  c.support_reachable = p.dr_support == DrSupport::Reachable;
  c.grid_spacing = p.dr_support_grid.spacing;
  c.grid_window = p.dr_support_grid.window;
  c.cell_losses = p.dr_support_grid.cell_losses;
  c.grid_margin = p.dr_support_grid.margin;
  c.feature_rel_tol = p.features.rel_tol;
  c.feature_max_rank = p.features.max_rank;
  for (const auto& [name, l] : p.obstacle_classes)
    c.classes[name] = {l.v_min,     l.v_max,     l.a_min,     l.a_max, l.steer_max,
                       l.wheelbase, l.theta_min, l.theta_max, l.y_min, l.y_max};
  c.default_class = p.default_obstacle_class;
  return c;
}

}  // namespace drcmpc::oracle
