#include "core/predict/ckme_model.h"

#include <cmath>
#include <stdexcept>

namespace drcmpc {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& why) {
  throw std::invalid_argument(field + ": " + why);
}

void requireFinite(const Eigen::MatrixXd& M, const std::string& field) {
  for (Eigen::Index r = 0; r < M.rows(); ++r)
    for (Eigen::Index c = 0; c < M.cols(); ++c)
      if (!std::isfinite(M(r, c)))
        fail(field, "row " + std::to_string(r) + " column " + std::to_string(c) +
                        " is not a finite number");
}

}  // namespace

void CkmeModel::validate() const {
  if (horizon < 1 || horizon > 50) fail("horizon", "must be in [1, 50]");
  if (!(dt > 0.0) || !std::isfinite(dt)) fail("dt", "must be a positive number");
  if (!(lambda > 0.0) || !std::isfinite(lambda)) fail("lambda", "must be a positive number");
  if (static_cast<int>(steps.size()) != horizon)
    fail("steps", "has " + std::to_string(steps.size()) +
                      " entries, expected horizon = " + std::to_string(horizon));
  for (size_t s = 0; s < steps.size(); ++s) {
    const CkmeStepData& st = steps[s];
    const std::string f = "steps[" + std::to_string(s) + "]";
    if (st.i != static_cast<int>(s) + 1)
      fail(f + ".i", "is " + std::to_string(st.i) + ", expected " + std::to_string(s + 1));
    if (st.Z.rows() < 1) fail(f + ".Z", "must hold at least one context row");
    if (st.Z.cols() != contextDim(st.i))
      fail(f + ".Z", "rows have " + std::to_string(st.Z.cols()) + " entries, expected " +
                         std::to_string(contextDim(st.i)) + " for context '" + toString(context) +
                         "'");
    if (st.P.rows() != st.Z.rows())
      fail(f + ".P",
           "has " + std::to_string(st.P.rows()) + " rows, Z has " + std::to_string(st.Z.rows()));
    if (st.P.cols() != 2) fail(f + ".P", "rows must be [x, y]");
    requireFinite(st.Z, f + ".Z");
    requireFinite(st.P, f + ".P");
    if (!(st.input_length_scale > 0.0) || !std::isfinite(st.input_length_scale))
      fail(f + ".input_length_scale", "must be a positive number");
    if (!(st.output_length_scale > 0.0) || !std::isfinite(st.output_length_scale))
      fail(f + ".output_length_scale", "must be a positive number");
    if (st.epsilon && (!(*st.epsilon >= 0.0) || !std::isfinite(*st.epsilon)))
      fail(f + ".epsilon", "must be a non-negative number");
  }
}

const char* toString(CkmeFrame f) {
  return f == CkmeFrame::EgoRelativeX ? "ego_relative_x" : "absolute";
}
const char* toString(CkmeOutput o) {
  return o == CkmeOutput::ResidualCv ? "residual_cv" : "position";
}
const char* toString(CkmeContext c) {
  return c == CkmeContext::Paper ? "paper" : "paper+obstacle_velocity";
}

}  // namespace drcmpc
