#pragma once
// A family of planning instances built independently of the project's trainer: each one a
// synthetic CKME model (an ordinary model file's content) and a DRCMPC plan request, drawn at
// random from a recipe a new user would follow, so that the planner can be measured on data that
// no part of the project was tuned on.
//
// One instance (seeded by (seed, id), so that any instance can be remade alone):
//   model    N_s in {8, 16, 32, 64} samples per step, horizon 8, Ts = 0.1 s, residual_cv
//            outputs in the ego_relative_x frame, paper context, lambda = 1e-4. Sample j: the
//            ego's straight-line plan at a speed in [8, 12] m/s from a start spread by
//            sigma_start in [0.05, 0.15] m, with 0.05 m noise on every planned position; the
//            obstacle starts at the instance's offset (dx0, y0) ahead, is observed with 0.1 m
//            noise at its nominal speed and heading, and truly moves at the nominal speed
//            + N(0, 0.2) m/s and heading N(0, 0.05) rad; its sample positions carry 0.03 m noise.
//            Length scales: the median heuristic of the step's contexts (inputs) and outputs,
//            each times a factor that is 1 with probability 1/2 and else log-uniform in
//            [0.3, 3]. Each step's epsilon is the instance's.
//   request  the ego at (px0 in [0, 3], y0_ego, 0, v in [8, 12]); 1-4 obstacles, the first at the
//            model's nominal offset and speed, the others 10 m apart ahead at lateral offsets in
//            [0, 1.8] m and speeds in [0, 3] m/s; epsilon log-uniform in [0.01, 1]; alpha 0.1,
//            d_safe 0.5 m^2.
// The fitting here (contexts, outputs, median heuristic) is this file's own: it shares only the
// model format and the context definition (core/predict/context.h) with the trainer.
#include <cstdint>
#include <string>
#include <vector>

#include "core/planner/plan_types.h"
#include "core/predict/ckme_model.h"

namespace drcmpc {

struct IndependentInstance {
  int id = 0;
  CkmeModel model;
  PlanRequest request;
  // What was drawn, for reports.
  int samples = 8;
  int obstacles = 1;
  double input_scale_factor = 1.0;   // times the median heuristic
  double output_scale_factor = 1.0;  // times the median heuristic
  double epsilon = 0.1;
  std::string describe() const;  // one line: the drawn parameters
};

// Instance `id` of the family `seed` (the same pair always gives the same instance, bit for bit).
IndependentInstance makeIndependentInstance(std::uint64_t seed, int id);

// Instances 0 .. count-1 of the family `seed`.
std::vector<IndependentInstance> makeIndependentInstances(std::uint64_t seed, int count);

}  // namespace drcmpc
