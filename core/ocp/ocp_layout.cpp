#include "core/ocp/ocp_layout.h"

#include <numeric>

namespace drcmpc {

OcpLayout::OcpLayout(int N, int n_obs, std::vector<int> ranks, bool soft_constraints)
    : horizon(N), obstacles(n_obs), dr_rank(std::move(ranks)), soft(soft_constraints) {
  int next = 6 * N;
  if (hasDr()) {
    for (int o = 0; o < obstacles; ++o)
      for (int i = 1; i <= N; ++i) {
        dr_offset_.push_back(next);
        next += dr_rank[static_cast<std::size_t>(i - 1)] + 2;
      }
  }
  slack_offset_ = next;
  if (soft) next += obstacles * N;
  size_ = next;
}

std::vector<int> OcpLayout::successors() const {
  std::vector<int> s(static_cast<std::size_t>(size_));
  std::iota(s.begin(), s.end(), 0);
  for (int v = 0; v < 6 * (horizon - 1); ++v) s[static_cast<std::size_t>(v)] = v + 6;
  for (int o = 0; o < obstacles; ++o)
    for (int i = 1; i < horizon; ++i) {
      if (hasDr() &&
          dr_rank[static_cast<std::size_t>(i - 1)] == dr_rank[static_cast<std::size_t>(i)])
        for (int v = drBlock(o, i); v <= drG0(o, i); ++v)
          s[static_cast<std::size_t>(v)] = v + (drBlock(o, i + 1) - drBlock(o, i));
      if (soft) s[static_cast<std::size_t>(slack(o, i))] = slack(o, i + 1);
    }
  return s;
}

}  // namespace drcmpc
