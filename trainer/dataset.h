#pragma once
// Turns recorded interaction (ego and obstacle trajectories sampled every Ts) into CKME datasets
// D_i = {(z_i, output_i)} (paper "Data generation and training"), using exactly the context and
// output definitions the predictor queries with (core/predict/context.h).
#include <Eigen/Dense>
#include <vector>

#include "core/model/bicycle.h"
#include "core/predict/context.h"

namespace drcmpc {

struct InteractionEpisode {
  std::vector<State> ego;       // x_ego(0..T)
  std::vector<State> obstacle;  // x_obs(0..T), same length
};

struct StepDataset {
  Eigen::MatrixXd Z;  // pairs x dim(z_i)
  Eigen::MatrixXd P;  // pairs x 2
};

// Every (episode, t) with t + i inside the episode yields one pair for step i.
StepDataset buildStepDataset(const ContextSpec& spec, int i,
                             const std::vector<InteractionEpisode>& episodes);

}  // namespace drcmpc
