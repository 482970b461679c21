#pragma once
// Where the robustness dial stops (docs/robustness.md, "The dial"): the saturation radius
//
//   eps_sat = min { ||Phi^T (w - c)|| : w in simplex, sum over j in J of w_j >= alpha },
//   J = the support points of the largest loss,
//
// the smallest radius at which the MMD ball around the centre c holds a distribution whose
// alpha-tail lies on the largest loss, so that its CVaR, and hence the worst case B(eps), equals
// max_j c_j. B is non-decreasing and concave in eps on [0, eps_sat] and constant after it: a radius
// past eps_sat asks nothing more of the plan.
//
// Solved by accelerated projected gradient (FISTA: nearestInMmd, core/risk/simplex_distance.h).
// The projection onto the feasible set is the simplex projection when that already puts alpha on
// J; otherwise the constraint is active at the projection (a convex set cut by a half-space), and
// the set splits into alpha times the simplex on J and (1 - alpha) times the simplex on the rest.
// The radius is evaluated at the final feasible w, so it is an upper bound of eps_sat: the ball
// of that radius does saturate.
#include <Eigen/Dense>

namespace drcmpc {

struct SaturationRadius {
  double radius = 0.0;  // ||Phi^T (w - c)|| at w
  Eigen::VectorXd w;    // a distribution at that radius with CVaR = max loss
  int iterations = 0;
};

// phi: m x r features over the support, centre: m weights (a distribution or the signed CKME
// weights), losses: m, alpha in (0, 1]. Throws std::invalid_argument on mismatched sizes.
SaturationRadius saturationRadius(const Eigen::MatrixXd& phi, const Eigen::VectorXd& centre,
                                  const Eigen::VectorXd& losses, double alpha,
                                  int max_iterations = 400, double tolerance = 1e-10);

}  // namespace drcmpc
