#pragma once
// Where every decision variable of the receding-horizon OCP lives in the NLP vector.
//
//   [u(0) x(1)] [u(1) x(2)] ... [u(N-1) x(N)]      6 per step, interleaved so the KKT matrix is
//                                                   banded in time
//   DR blocks  (DRCMPC only): per obstacle o, step i: [w (r_i), t, g0]
//   L1 slacks  (soft problems only): one per obstacle and step
//
// x(0) and u(-1) are parameters, not variables.
#include <cstddef>
#include <vector>

namespace drcmpc {

struct OcpLayout {
  int horizon = 8;
  int obstacles = 0;
  std::vector<int> dr_rank;  // r_i per step (empty: no DR blocks)
  bool soft = false;

  OcpLayout() = default;
  OcpLayout(int N, int n_obs, std::vector<int> ranks, bool soft_constraints);

  int u(int k, int j) const { return 6 * k + j; }            // k = 0..N-1
  int x(int k, int j) const { return 6 * (k - 1) + 2 + j; }  // k = 1..N
  bool hasDr() const { return !dr_rank.empty(); }
  int drBlock(int o, int i) const {
    return dr_offset_[static_cast<std::size_t>(o * horizon + i - 1)];
  }
  int drW(int o, int i, int j) const { return drBlock(o, i) + j; }
  int drT(int o, int i) const { return drBlock(o, i) + dr_rank[static_cast<std::size_t>(i - 1)]; }
  int drG0(int o, int i) const { return drT(o, i) + 1; }
  int slack(int o, int i) const { return slack_offset_ + o * horizon + (i - 1); }
  int size() const { return size_; }
  // successor[v]: the variable that holds v's role one step later (v itself at the horizon's
  // end); used to shift a warm start by one step.
  std::vector<int> successors() const;

 private:
  std::vector<int> dr_offset_;
  int slack_offset_ = 0;
  int size_ = 0;
};

}  // namespace drcmpc
