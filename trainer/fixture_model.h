#pragma once
// A small CKME model made from simulated obstacle motion, for tests, benchmarks and the demo
// (the full trainer fits on MPC-driven interaction; this fixture needs no solver).
//
// Each episode: the ego starts at (0, 0.5) at a random speed in [8, 12] m/s and follows a random
// open-loop plan (constant acceleration in [-1, 1] m/s^2, and with probability 1/2 a lane change
// to 1.5 m starting at a random time). The obstacle starts ahead in the ego's lane (x in
// [8, 14] m, speed in [0.5, 2] m/s) and reacts like the paper's cooperative obstacle would: when
// the ego is within 12 m behind it and laterally within 0.9 m, it steers towards the other lane
// and speeds up in proportion to the closing speed; otherwise it returns to its lane centre.
// Both agents move by the bicycle model. Episodes are seeded: the same options give the same
// model, bit for bit.
#include <cstdint>

#include "core/predict/ckme_model.h"
#include "trainer/dataset.h"

namespace drcmpc {

struct FixtureOptions {
  int episodes = 40;
  int steps = 60;   // per episode (6 s at Ts = 0.1)
  int samples = 8;  // N_s per step, drawn at random from all pairs
  int horizon = 8;
  std::uint64_t seed = 7;
  CkmeFrame frame = CkmeFrame::EgoRelativeX;
  CkmeOutput output = CkmeOutput::ResidualCv;
  double epsilon = 0.1;  // stored as each step's epsilon
};

std::vector<InteractionEpisode> simulateFixtureEpisodes(const FixtureOptions& opt);
// Fits a model on simulateFixtureEpisodes(opt): random N_s pairs per step, median-heuristic
// length scales on inputs and outputs, lambda = 1e-4.
CkmeModel makeFixtureModel(const FixtureOptions& opt);

}  // namespace drcmpc
