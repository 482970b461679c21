#include "bicycle_oracle.h"

#include <cmath>

namespace drcmpc::oracle {

std::vector<State> resimulate(const State& x0, const std::vector<Control>& controls, double dt,
                              double wheelbase) {
  std::vector<State> x{x0};
  for (const Control& u : controls) {
    const State& s = x.back();
    State n;
    n << s[0] + dt * s[3] * std::cos(s[2]), s[1] + dt * s[3] * std::sin(s[2]),
        s[2] + dt * s[3] * std::tan(u[1]) / wheelbase, s[3] + dt * u[0];
    x.push_back(n);
  }
  return x;
}

}  // namespace drcmpc::oracle
