#pragma once
// Small statistics the claims and the report use (quantiles: core/sim/episode.h).
//   spearman(x, y)  Pearson correlation of the ranks (ties get their average rank); 0 when a
//                   side is constant or there are fewer than 2 points
//   linearFit       least squares y = a + b x, with R^2 = 1 - SS_res / SS_tot (1 when y is
//                   constant and fitted exactly)
#include <vector>

namespace drcmpc {

double median(std::vector<double> values);
double spearman(const std::vector<double>& x, const std::vector<double>& y);

struct LinearFit {
  double intercept = 0.0, slope = 0.0, r2 = 0.0;
};
LinearFit linearFit(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace drcmpc
