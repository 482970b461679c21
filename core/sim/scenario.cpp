#include "core/sim/scenario.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

namespace drcmpc {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& why) {
  throw std::invalid_argument(field + ": " + why);
}

void requireFinite(double v, const std::string& field) {
  if (!std::isfinite(v)) fail(field, "must be a finite number");
}

void checkState(const State& x, const std::string& field) {
  static const char* names[] = {"px", "py", "theta", "v"};
  for (int k = 0; k < 4; ++k) requireFinite(x[k], field + "." + names[k]);
  if (x[kV] < 0.0) fail(field + ".v", "must be >= 0");
}

void checkDistribution(const Distribution& d, const std::string& field) {
  switch (d.kind) {
    case Distribution::Kind::Fixed:
      requireFinite(d.value, field + ".value");
      break;
    case Distribution::Kind::Uniform:
      requireFinite(d.lo, field + ".uniform[0]");
      requireFinite(d.hi, field + ".uniform[1]");
      if (d.lo > d.hi) fail(field, "uniform bounds must satisfy lo <= hi");
      break;
    case Distribution::Kind::Normal:
      requireFinite(d.mean, field + ".mean");
      requireFinite(d.stddev, field + ".std");
      if (d.stddev < 0.0) fail(field + ".std", "must be >= 0");
      if (d.lo > d.hi) fail(field, "clip bounds must satisfy min <= max");
      break;
  }
}

}  // namespace

double Distribution::sample(std::mt19937_64& rng) const {
  switch (kind) {
    case Kind::Fixed:
      return value;
    case Kind::Uniform:
      return std::uniform_real_distribution<double>(lo, hi)(rng);
    case Kind::Normal:
      return std::clamp(std::normal_distribution<double>(mean, stddev)(rng), lo, hi);
  }
  return value;
}

bool Randomization::empty() const {
  if (ego.v || ego.v_ref || ego.lane_change_probability > 0.0) return false;
  for (const ObstacleRandomization& o : obstacles)
    if (o.px || o.v) return false;
  return true;
}

void Scenario::validate() const {
  if (name.empty()) fail("name", "must not be empty");
  if (steps < 1 || steps > 100000) fail("steps", "must be in [1, 100000]");
  if (!std::isfinite(d_safe) || d_safe <= 0.0) fail("d_safe_m2", "must be a finite number > 0");
  checkState(ego.initial, "ego.state");
  requireFinite(ego.v_ref, "ego.v_ref_mps");
  if (ego.v_ref < 0.0) fail("ego.v_ref_mps", "must be >= 0");
  requireFinite(ego.y_ref, "ego.y_ref_m");
  for (size_t c = 0; c < ego.lane_changes.size(); ++c) {
    const std::string f = "ego.lane_changes[" + std::to_string(c) + "]";
    requireFinite(ego.lane_changes[c].t, f + ".t_s");
    requireFinite(ego.lane_changes[c].y_ref, f + ".y_ref_m");
    if (ego.lane_changes[c].t < 0.0) fail(f + ".t_s", "must be >= 0");
  }
  std::set<std::string> ids;
  for (size_t o = 0; o < obstacles.size(); ++o) {
    const std::string f = "obstacles[" + std::to_string(o) + "]";
    const ObstacleSpec& ob = obstacles[o];
    if (ob.id.empty()) fail(f + ".id", "must not be empty");
    if (ob.id == "ego") fail(f + ".id", "'ego' is the ego's id");
    if (!ids.insert(ob.id).second) fail(f + ".id", "'" + ob.id + "' is not unique");
    checkState(ob.initial, f + ".state");
    requireFinite(ob.goal[0], f + ".goal.px");
    requireFinite(ob.goal[1], f + ".goal.py");
    if (!std::isfinite(ob.v_max) || ob.v_max <= 0.0) fail(f + ".v_max_mps", "must be > 0");
    if (ob.initial[kV] > ob.v_max) fail(f + ".state.v", "exceeds v_max_mps");
  }
  if (!std::isfinite(obstacle_mpc.goal_x) || obstacle_mpc.goal_x < 0.0)
    fail("obstacle_mpc.goal_weight_x", "must be a finite number >= 0");
  if (!std::isfinite(obstacle_mpc.goal_y) || obstacle_mpc.goal_y < 0.0)
    fail("obstacle_mpc.goal_weight_y", "must be a finite number >= 0");
  for (double s : {noise.position, noise.heading, noise.speed})
    if (!std::isfinite(s) || s < 0.0) fail("observation_noise", "standard deviations must be >= 0");
  if (randomize.ego.v) checkDistribution(*randomize.ego.v, "randomize.ego.v_mps");
  if (randomize.ego.v_ref) checkDistribution(*randomize.ego.v_ref, "randomize.ego.v_ref_mps");
  const double p = randomize.ego.lane_change_probability;
  if (!std::isfinite(p) || p < 0.0 || p > 1.0)
    fail("randomize.ego.lane_change.probability", "must be in [0, 1]");
  checkDistribution(randomize.ego.lane_change_t, "randomize.ego.lane_change.t_s");
  if (randomize.obstacles.size() > obstacles.size())
    fail("randomize.obstacles", "has more entries than there are obstacles");
  for (size_t o = 0; o < randomize.obstacles.size(); ++o) {
    const std::string f = "randomize.obstacles[" + std::to_string(o) + "]";
    if (randomize.obstacles[o].px) checkDistribution(*randomize.obstacles[o].px, f + ".px_m");
    if (randomize.obstacles[o].v) checkDistribution(*randomize.obstacles[o].v, f + ".v_mps");
  }
}

Scenario sampleScenario(const Scenario& s, std::mt19937_64& rng) {
  Scenario out = s;
  out.randomize = Randomization{};
  const EgoRandomization& e = s.randomize.ego;
  // Draw in a fixed order, whether or not an entry is present, so that adding one randomised
  // quantity does not reshuffle the others.
  const double ego_v = e.v ? e.v->sample(rng) : s.ego.initial[kV];
  const double v_ref = e.v_ref ? e.v_ref->sample(rng) : s.ego.v_ref;
  const double u_change = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
  const double t_change = e.lane_change_t.sample(rng);
  out.ego.initial[kV] = std::max(0.0, ego_v);
  out.ego.v_ref = std::max(0.0, v_ref);
  if (u_change < e.lane_change_probability)
    out.ego.lane_changes.push_back({std::max(0.0, t_change), e.lane_sum - s.ego.y_ref});
  for (size_t o = 0; o < s.obstacles.size(); ++o) {
    const ObstacleRandomization r =
        o < s.randomize.obstacles.size() ? s.randomize.obstacles[o] : ObstacleRandomization{};
    const double px = r.px ? r.px->sample(rng) : s.obstacles[o].initial[kPx];
    const double v = r.v ? r.v->sample(rng) : s.obstacles[o].initial[kV];
    out.obstacles[o].initial[kPx] = px;
    out.obstacles[o].initial[kV] = std::clamp(v, 0.0, s.obstacles[o].v_max);
  }
  return out;
}

}  // namespace drcmpc
