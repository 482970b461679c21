#include "core/model/bicycle.h"

#include <cmath>

namespace drcmpc {

State BicycleModel::step(const State& x, const Control& u) const {
  const double v = x[kV], th = x[kTheta];
  State n;
  n[kPx] = x[kPx] + dt * v * std::cos(th);
  n[kPy] = x[kPy] + dt * v * std::sin(th);
  n[kTheta] = th + dt * v * std::tan(u[kSteer]) / wheelbase;
  n[kV] = v + dt * u[kAccel];
  return n;
}

Eigen::Matrix<double, 4, 6> BicycleModel::jacobian(const State& x, const Control& u) const {
  const double v = x[kV], th = x[kTheta], c = std::cos(th), s = std::sin(th);
  const double tn = std::tan(u[kSteer]), sec2 = 1.0 + tn * tn;
  Eigen::Matrix<double, 4, 6> J = Eigen::Matrix<double, 4, 6>::Zero();
  J.topLeftCorner<4, 4>().setIdentity();
  J(kPx, kTheta) = -dt * v * s;
  J(kPx, kV) = dt * c;
  J(kPy, kTheta) = dt * v * c;
  J(kPy, kV) = dt * s;
  J(kTheta, kV) = dt * tn / wheelbase;
  J(kTheta, 4 + kSteer) = dt * v * sec2 / wheelbase;
  J(kV, 4 + kAccel) = dt;
  return J;
}

Eigen::Matrix<double, 6, 6> BicycleModel::weightedHessian(const State& x, const Control& u,
                                                          const Eigen::Vector4d& w) const {
  const double v = x[kV], th = x[kTheta], c = std::cos(th), s = std::sin(th);
  const double tn = std::tan(u[kSteer]), sec2 = 1.0 + tn * tn;
  const int d = 4 + kSteer;
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  // px+: -dt v s (theta), dt c (v)
  H(kTheta, kTheta) += w[kPx] * (-dt * v * c) + w[kPy] * (-dt * v * s);
  H(kTheta, kV) += w[kPx] * (-dt * s) + w[kPy] * (dt * c);
  // theta+: dt v tan(delta) / L
  H(kV, d) += w[kTheta] * dt * sec2 / wheelbase;
  H(d, d) += w[kTheta] * dt * v * 2.0 * sec2 * tn / wheelbase;
  H(kV, kTheta) = H(kTheta, kV);
  H(d, kV) = H(kV, d);
  return H;
}

}  // namespace drcmpc
