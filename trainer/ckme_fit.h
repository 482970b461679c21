#pragma once
// Fits a CKME model (core/predict/ckme_model.h) to recorded interaction: for every step
// i = 1..N, independently,
//   1. D_i = buildStepDataset(spec, i, episodes)                       (trainer/dataset.h)
//   2. hold out whole episodes (a seeded test_fraction of them, the same for every step): rows
//      of one episode are consecutive instants and nearly repeat each other, so a row-wise split
//      would let the test rows' neighbours into training and flatter the held-out error;
//      the other episodes' rows form the selection pool
//   3. input length scale l_in on a seeded subsample of the pool   (trainer/gp_length_scale.h;
//      GP likelihood with the noise estimated alongside, or the median heuristic)
//   4. N_s training pairs by the search on the pool                (trainer/subset_search.h)
//   5. output length scale l_out: median heuristic, floored        (docs/problem.md section 4.4)
//   6. epsilon_i by the bootstrap at pool contexts not chosen       (trainer/epsilon_bootstrap.h)
// and reports, on the held-out episodes only, the mean squared prediction error [m^2] of the
// chosen subset, the median over random subsets of the same size, and the constant-velocity
// prediction (the NMPC baseline, ||p_obs(i) - p_cv(i)||^2: in the residual form the residual
// itself, in the position form recomputed from the same episodes).
//
// Reproducible: every random draw comes from a stream seeded by (seed, purpose, i)
// (trainer/seed_stream.h), so the model is bit-identical for any number of threads.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/predict/ckme_model.h"
#include "core/predict/context.h"
#include "core/risk/ball_centre.h"
#include "trainer/dataset.h"
#include "trainer/gp_length_scale.h"

namespace drcmpc {

// What is fitted: the model's form (docs/model-format.md) and horizon.
struct CkmeFitSpec {
  CkmeFrame frame = CkmeFrame::EgoRelativeX;
  CkmeOutput output = CkmeOutput::ResidualCv;
  CkmeContext context = CkmeContext::Paper;
  int horizon = 8;  // N
  double dt = 0.1;  // Ts [s], the episodes' sampling period

  ContextSpec contextSpec() const { return {frame, output, context, dt}; }
};

struct FitOptions {
  int samples = 8;       // N_s training pairs per step
  double lambda = 1e-4;  // CKME regulariser (the Gram matrix gets N_s lambda on its diagonal)
  LengthScaleMethod input_scale = LengthScaleMethod::MarginalLikelihood;
  // Pool rows (a seeded subsample) that the input length scale is fitted on: the likelihood
  // costs one O(n^3) tridiagonalisation per length scale tried, about 30 of them.
  int length_scale_points = 256;
  int search_restarts = 4;   // independent local searches per step
  int search_budget = 2000;  // evaluations of the search objective per step, all restarts
  // Pool rows (a seeded subsample) the search measures its error on; bounds the cost of one
  // evaluation at O(points (d + N_s)).
  int search_evaluation_points = 1000;  // > samples
  // [m] the output kernel's length scale, which is the MMD ball's geometry (the CKME's weights and
  // prediction come from the input kernel alone): what "close" means for the robustness radius
  // (docs/robustness.md, "The dial"). 0: the median heuristic over the outputs, floored at
  // min_output_length_scale (the paper's way).
  double ambiguity_length_scale = 0.5;
  // [m] floor on the median heuristic's output length scale: outputs closer than this are the
  // same position for a collision constraint at sqrt(d_safe) = 0.71 m.
  double min_output_length_scale = 0.05;
  int random_subsets = 20;     // for the random-subset baseline of the report (0: skip it)
  double test_fraction = 0.2;  // of the episodes, held out for the report (at least one)
  bool calibrate_epsilon = true;
  int bootstrap_resamples = 200;  // B
  int bootstrap_contexts = 100;   // held-out pool contexts the distances are taken at
  double epsilon_confidence = 0.95;
  // The ball's centre the radius is calibrated around (the planner's dr_centre).
  DrCentre epsilon_centre = DrCentre::Distribution;
  std::uint64_t seed = 1;
  int threads = 1;  // steps fitted in parallel; the result does not depend on it

  // False (with a message naming the field) when an option is out of range.
  bool isValid(std::string* error) const;
};

struct StepFitReport {
  int i = 0;           // step
  int pairs = 0;       // rows of D_i
  int test_pairs = 0;  // of those, in held-out episodes
  double input_length_scale = 0.0, output_length_scale = 0.0;
  // The GP's estimated noise-to-signal variance ratio g behind input_length_scale (0 for the
  // median heuristic): near 0, z determines the output; large, it hardly does.
  double gp_noise_ratio = 0.0;
  // Held-out mean squared prediction errors [m^2].
  double mse_selected = 0.0;       // the chosen N_s pairs
  double mse_random_median = 0.0;  // median over random_subsets random N_s-subsets (NaN if 0)
  double mse_constant_velocity = 0.0;
  std::optional<double> epsilon;  // calibrated radius, when calibrate_epsilon
};

// Throws std::invalid_argument with the reason (field, episode or step named) for invalid
// options or episodes, fewer than two episodes, or a step with too few pairs for N_s training
// points plus held-out data. `progress`, if set, is called after each finished step with
// (steps done, horizon); with threads > 1 from the worker threads, one call at a time. An
// exception thrown by it stops the fit (steps already running finish) and is rethrown here:
// that is how a caller cancels.
CkmeModel fitCkmeModel(const std::vector<InteractionEpisode>& episodes, const CkmeFitSpec& spec,
                       const FitOptions& options, std::vector<StepFitReport>* report = nullptr,
                       std::function<void(int done, int total)> progress = {});

}  // namespace drcmpc
