#include "trainer/fixture_model.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "core/predict/rbf_kernel.h"

namespace drcmpc {

std::vector<InteractionEpisode> simulateFixtureEpisodes(const FixtureOptions& opt) {
  std::mt19937_64 rng(opt.seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const BicycleModel model;
  std::vector<InteractionEpisode> out;
  for (int e = 0; e < opt.episodes; ++e) {
    State ego(0.0, 0.5, 0.0, 8.0 + 4.0 * U(rng));
    State obs(8.0 + 6.0 * U(rng), 0.5, 0.0, 0.5 + 1.5 * U(rng));
    const double ego_acc = -1.0 + 2.0 * U(rng);
    const bool lane_change = U(rng) < 0.5;
    const int change_at = static_cast<int>(opt.steps * U(rng));
    const double obs_lane = obs[kPy];
    InteractionEpisode ep;
    for (int t = 0; t <= opt.steps; ++t) {
      ep.ego.push_back(ego);
      ep.obstacle.push_back(obs);
      // Ego: open loop, lateral PD to its target lane.
      const double ego_lane = lane_change && t >= change_at ? 1.5 : 0.5;
      const double ego_steer =
          std::clamp(0.3 * (ego_lane - ego[kPy]) - 0.8 * ego[kTheta], -0.5, 0.5);
      ego = model.step(ego, Control(ego_acc, ego_steer));
      ego[kV] = std::clamp(ego[kV], 0.0, 15.0);
      ego[kPy] = std::clamp(ego[kPy], 0.0, 2.0);
      // Obstacle: yields to a closing ego by moving over and speeding up.
      const double gap = obs[kPx] - ego[kPx];
      const bool threatened = gap > -1.0 && gap < 12.0 && std::abs(obs[kPy] - ego[kPy]) < 0.9;
      const double target_y = threatened ? (ego[kPy] < 1.0 ? 1.5 : 0.5) : obs_lane;
      const double closing = std::max(ego[kV] - obs[kV], 0.0);
      const double acc = std::clamp(threatened ? 0.3 * closing : 0.5 * (1.0 - obs[kV]), -4.0, 4.0);
      const double steer = std::clamp(0.4 * (target_y - obs[kPy]) - 1.0 * obs[kTheta], -0.5, 0.5);
      obs = model.step(obs, Control(acc, steer));
      obs[kV] = std::clamp(obs[kV], 0.0, 10.0);
      obs[kPy] = std::clamp(obs[kPy], 0.0, 2.0);
    }
    out.push_back(std::move(ep));
  }
  return out;
}

CkmeModel makeFixtureModel(const FixtureOptions& opt) {
  const auto episodes = simulateFixtureEpisodes(opt);
  CkmeModel m;
  m.name = "fixture";
  m.version = 1;
  m.horizon = opt.horizon;
  m.frame = opt.frame;
  m.output = opt.output;
  m.metadata_json = R"({"source": "trainer/fixture_model.h", "seed": )" + std::to_string(opt.seed) +
                    R"(, "episodes": )" + std::to_string(opt.episodes) + "}";
  const ContextSpec spec = ContextSpec::of(m);
  std::mt19937_64 rng(opt.seed ^ 0x9E3779B97F4A7C15ull);
  for (int i = 1; i <= opt.horizon; ++i) {
    const StepDataset all = buildStepDataset(spec, i, episodes);
    std::vector<Eigen::Index> idx(static_cast<size_t>(all.Z.rows()));
    std::iota(idx.begin(), idx.end(), 0);
    std::shuffle(idx.begin(), idx.end(), rng);
    const Eigen::Index ns = std::min<Eigen::Index>(opt.samples, all.Z.rows());
    CkmeStepData d;
    d.i = i;
    d.Z.resize(ns, all.Z.cols());
    d.P.resize(ns, 2);
    for (Eigen::Index k = 0; k < ns; ++k) {
      d.Z.row(k) = all.Z.row(idx[static_cast<size_t>(k)]);
      d.P.row(k) = all.P.row(idx[static_cast<size_t>(k)]);
    }
    d.input_length_scale = medianHeuristicLengthScale(d.Z);
    d.output_length_scale = medianHeuristicLengthScale(d.P);
    d.epsilon = opt.epsilon;
    m.steps.push_back(std::move(d));
  }
  return m;
}

}  // namespace drcmpc
