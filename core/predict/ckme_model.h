#pragma once
// A CKME model as stored in a model file (docs/model-format.md), without any file format: the
// io/ layer turns JSON into this struct and back. One dataset D_i per prediction step i = 1..N
// (paper eq:contextual_prediction, eq:empirical_ckme_def).
//
// Context row z_i (dimension 2(i+1), +2 with obstacle velocity), with o = (px(0), 0) in the
// ego_relative_x frame and o = (0, 0) in the absolute frame:
//   z_i = [ p(0) - o, p(1) - p(0), ..., p(i-1) - p(0), p_obs(0) - o, (v_obs cos th_obs, v_obs sin
//   th_obs) ]
// Output row (2 entries):
//   residual_cv: p_obs(i) - ( p_obs(0) + i Ts v_obs(0) [cos th_obs(0), sin th_obs(0)] )
//   position:    p_obs(i) - o
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

namespace drcmpc {

enum class CkmeFrame { EgoRelativeX, Absolute };
enum class CkmeOutput { ResidualCv, Position };
enum class CkmeContext { Paper, PaperObstacleVelocity };

struct CkmeStepData {
  int i = 1;                         // prediction step (1..N)
  Eigen::MatrixXd Z;                 // N_s x dim(z_i) contexts
  Eigen::MatrixXd P;                 // N_s x 2 outputs [m]
  double input_length_scale = 1.0;   // RBF length scale on contexts [m]
  double output_length_scale = 1.0;  // RBF length scale on outputs [m]
  std::optional<double> epsilon;     // calibrated MMD radius for this step, if any
};

struct CkmeModel {
  std::string name = "unnamed";
  int version = 0;
  int horizon = 8;  // N
  double dt = 0.1;  // Ts [s]
  CkmeFrame frame = CkmeFrame::EgoRelativeX;
  CkmeOutput output = CkmeOutput::ResidualCv;
  CkmeContext context = CkmeContext::Paper;
  double lambda = 1e-4;  // CKME regulariser; the Gram matrix gets N_s * lambda on its diagonal
  std::vector<CkmeStepData> steps;
  std::string metadata_json = "{}";  // opaque to the core; kept for round trips

  // Dimension of z_i for this model's context variant.
  int contextDim(int i) const { return 2 * (i + 1) + (context == CkmeContext::Paper ? 0 : 2); }
  // Throws std::invalid_argument naming the offending field (e.g. "steps[3].Z: row 2 has 9
  // columns, expected 10") when dimensions, finiteness or positivity do not hold.
  void validate() const;
};

const char* toString(CkmeFrame f);
const char* toString(CkmeOutput o);
const char* toString(CkmeContext c);

}  // namespace drcmpc
