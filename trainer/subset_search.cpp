#include "trainer/subset_search.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/predict/ckme_step.h"
#include "trainer/seed_stream.h"

namespace drcmpc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kRefreshEvery = 32;

void requireRows(const std::vector<int>& rows, Eigen::Index n, const char* what) {
  std::vector<char> seen(static_cast<size_t>(n), 0);
  for (int r : rows) {
    if (r < 0 || r >= n)
      throw std::invalid_argument(std::string("subset search: ") + what + " row " +
                                  std::to_string(r) + " is outside the dataset's " +
                                  std::to_string(n) + " rows");
    if (seen[static_cast<size_t>(r)]++)
      throw std::invalid_argument(std::string("subset search: ") + what + " row " +
                                  std::to_string(r) + " is listed twice");
  }
}

double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// J(S) and the one-swap neighbours of S, as in the header.
class SubsetObjective {
 public:
  struct State {
    std::vector<int> S;
    Eigen::MatrixXd Kss;   // N_s x N_s kernel among the members
    Eigen::MatrixXd Ainv;  // (K_SS + N_s lambda I)^{-1}
    Eigen::MatrixXd Kes;   // |E| x N_s kernel of the evaluation rows against the members
    Eigen::MatrixXd Ps;    // N_s x 2 member outputs
    Eigen::VectorXd err2;  // |E| squared errors of the prediction
    double J = kInf;
    int updates = 0;  // accepted swaps since the start
  };
  // A proposed swap's numbers, kept so that accepting it needs no kernel evaluations.
  struct Swap {
    int position = 0, row = 0;
    Eigen::VectorXd k_eval;  // |E| kernel of the evaluation rows against the newcomer
    Eigen::VectorXd k_own;   // N_s kernel of the new members against the newcomer
    Eigen::MatrixXd G;       // A^{-1} U (below)
    Eigen::Matrix2d M_inv;   // (C + U^T G)^{-1}
    Eigen::VectorXd err2;
    double J = kInf;
  };

  SubsetObjective(const Eigen::MatrixXd& Z, const Eigen::MatrixXd& P,
                  const std::vector<int>& evaluation, const SubsetSearchOptions& opt)
      : Z_(Z),
        P_(P),
        Ze_(selectRows(Z, evaluation)),
        Pe_(selectRows(P, evaluation)),
        eval_position_(static_cast<size_t>(Z.rows()), -1),
        scale_(-1.0 / (2.0 * opt.input_length_scale * opt.input_length_scale)),
        ridge_(opt.samples * opt.lambda) {
    for (size_t e = 0; e < evaluation.size(); ++e)
      eval_position_[static_cast<size_t>(evaluation[e])] = static_cast<int>(e);
  }

  int evaluationPosition(int row) const { return eval_position_[static_cast<size_t>(row)]; }

  State start(const std::vector<int>& S) const {
    State st;
    st.S = S;
    const auto m = static_cast<Eigen::Index>(S.size());
    st.Kss.resize(m, m);
    st.Kes.resize(Ze_.rows(), m);
    st.Ps = selectRows(P_, S);
    for (Eigen::Index j = 0; j < m; ++j) {
      for (Eigen::Index k = 0; k <= j; ++k)
        st.Kss(j, k) = st.Kss(k, j) = kernel(S[static_cast<size_t>(j)], S[static_cast<size_t>(k)]);
      st.Kes.col(j) = evaluationColumn(S[static_cast<size_t>(j)]);
    }
    refresh(st);
    return st;
  }

  // J after replacing member p by `row`, in O(|E| (d + N_s) + N_s^2). Only row and column p of
  // A = K_SS + N_s lambda I change (its diagonal stays 1 + N_s lambda): with t the new minus the
  // old column (t_p = 0), A' = A + t e_p^T + e_p t^T = A + U C U^T, U = [t, e_p],
  // C = [0 1; 1 0] = C^{-1}, and by Woodbury, for X = A^{-1} P' and G = A^{-1} U,
  //   W' = A'^{-1} P' = X - G (C + U^T G)^{-1} U^T X.
  // (C + U^T G is invertible because A and A' are positive definite.)
  void propose(const State& st, int p, int row, Swap& sw) const {
    sw.position = p;
    sw.row = row;
    sw.k_eval = evaluationColumn(row);
    const auto m = static_cast<Eigen::Index>(st.S.size());
    sw.k_own.resize(m);
    for (Eigen::Index j = 0; j < m; ++j)
      sw.k_own[j] = j == p ? 1.0 : kernel(st.S[static_cast<size_t>(j)], row);
    Eigen::MatrixXd Pn = st.Ps;
    Pn.row(p) = P_.row(row);
    Eigen::MatrixXd U(m, 2);
    U.col(0) = sw.k_own - st.Kss.col(p);
    U.col(1).setZero();
    U(p, 1) = 1.0;
    const Eigen::MatrixXd X = st.Ainv * Pn;
    sw.G = st.Ainv * U;
    Eigen::Matrix2d M = U.transpose() * sw.G;
    M(0, 1) += 1.0;
    M(1, 0) += 1.0;
    sw.M_inv = M.inverse();
    const Eigen::MatrixXd W = X - sw.G * (sw.M_inv * (U.transpose() * X));
    sw.J = kInf;
    if (!W.allFinite()) return;
    // K_ES' W = K_ES W + (k_new - K_ES e_p) W_p: the old column is never copied out.
    sw.err2 = (Pe_ - st.Kes * W - (sw.k_eval - st.Kes.col(p)) * W.row(p)).rowwise().squaredNorm();
    std::vector<int> S = st.S;
    S[static_cast<size_t>(p)] = row;
    sw.J = meanExcluding(sw.err2, S);
  }

  // Takes the swap: A'^{-1} = A^{-1} - G (C + U^T G)^{-1} G^T (Woodbury again, O(N_s^2)). Every
  // kRefreshEvery accepted swaps A is refactorised from scratch so that rounding cannot
  // accumulate over a long search (many swaps are accepted when N_s is large).
  void accept(State& st, const Swap& sw) const {
    st.S[static_cast<size_t>(sw.position)] = sw.row;
    st.Kss.row(sw.position) = sw.k_own.transpose();
    st.Kss.col(sw.position) = sw.k_own;
    st.Kes.col(sw.position) = sw.k_eval;
    st.Ps.row(sw.position) = P_.row(sw.row);
    if (++st.updates % kRefreshEvery == 0) return refresh(st);
    st.Ainv -= sw.G * sw.M_inv * sw.G.transpose();
    st.err2 = sw.err2;
    st.J = sw.J;
  }

 private:
  double kernel(int a, int b) const {
    return std::exp(scale_ * (Z_.row(a) - Z_.row(b)).squaredNorm());
  }
  Eigen::VectorXd evaluationColumn(int row) const {
    return (scale_ * (Ze_.rowwise() - Z_.row(row)).rowwise().squaredNorm().array()).exp().matrix();
  }
  // A^{-1}, the prediction errors and J of st from scratch; J = inf if A is not positive
  // definite (only possible with a lambda too small for the rounding of K_SS).
  void refresh(State& st) const {
    Eigen::MatrixXd A = st.Kss;
    A.diagonal().array() += ridge_;
    const Eigen::LLT<Eigen::MatrixXd> llt(A);
    st.J = kInf;
    if (llt.info() != Eigen::Success) return;
    st.Ainv = llt.solve(Eigen::MatrixXd::Identity(A.rows(), A.cols()));
    st.err2 = (Pe_ - st.Kes * (st.Ainv * st.Ps)).rowwise().squaredNorm();
    st.J = meanExcluding(st.err2, st.S);
  }
  double meanExcluding(const Eigen::VectorXd& err2, const std::vector<int>& S) const {
    double sum = err2.sum();
    Eigen::Index count = err2.size();
    for (int r : S) {
      const int e = evaluationPosition(r);
      if (e >= 0) sum -= err2[e], --count;
    }
    return count > 0 ? std::max(sum, 0.0) / static_cast<double>(count) : kInf;
  }

  const Eigen::MatrixXd& Z_;
  const Eigen::MatrixXd& P_;
  Eigen::MatrixXd Ze_, Pe_;
  std::vector<int> eval_position_;  // dataset row -> position in E, or -1
  double scale_;                    // -1 / (2 l^2)
  double ridge_;                    // N_s lambda
};

void requireValid(const SubsetSearchOptions& opt) {
  std::string error;
  if (!opt.isValid(&error)) throw std::invalid_argument("SubsetSearchOptions: " + error);
}

}  // namespace

bool SubsetSearchOptions::isValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (samples < 1) return fail("samples (N_s) must be at least 1");
  if (!(lambda > 0.0) || !std::isfinite(lambda)) return fail("lambda must be a positive number");
  if (!(input_length_scale > 0.0) || !std::isfinite(input_length_scale))
    return fail("input_length_scale must be a positive number");
  if (restarts < 1) return fail("restarts must be at least 1");
  if (budget < restarts) return fail("budget must be at least restarts (one evaluation each)");
  return true;
}

Eigen::MatrixXd selectRows(const Eigen::MatrixXd& M, const std::vector<int>& rows) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), M.cols());
  for (size_t k = 0; k < rows.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = M.row(rows[k]);
  return out;
}

SubsetSearchResult searchTrainingSubset(const Eigen::MatrixXd& Z, const Eigen::MatrixXd& P,
                                        const std::vector<int>& pool,
                                        const std::vector<int>& evaluation,
                                        const SubsetSearchOptions& opt) {
  requireValid(opt);
  if (Z.rows() != P.rows() || P.cols() != 2)
    throw std::invalid_argument("subset search: Z and P must have the same rows, P 2 columns");
  requireRows(pool, Z.rows(), "pool");
  requireRows(evaluation, Z.rows(), "evaluation");
  const int ns = opt.samples;
  if (static_cast<int>(pool.size()) < ns)
    throw std::invalid_argument("subset search: the pool has " + std::to_string(pool.size()) +
                                " rows, fewer than N_s = " + std::to_string(ns));
  const SubsetObjective objective(Z, P, evaluation, opt);
  // E \ S is never empty iff E has a row outside the pool or more pool rows than N_s.
  int eval_in_pool = 0;
  for (int r : pool) eval_in_pool += objective.evaluationPosition(r) >= 0;
  if (static_cast<int>(evaluation.size()) - eval_in_pool < 1 && eval_in_pool <= ns)
    throw std::invalid_argument(
        "subset search: every evaluation row could be a training point, leaving none to measure "
        "the error on; give more evaluation rows than N_s = " +
        std::to_string(ns));

  std::mt19937_64 rng(opt.seed);
  std::vector<char> member(static_cast<size_t>(Z.rows()), 0);
  // Evaluation rows that may join S (the error-weighted proposals draw from these).
  std::vector<int> eval_candidates;
  for (int r : pool)
    if (objective.evaluationPosition(r) >= 0) eval_candidates.push_back(r);
  std::sort(eval_candidates.begin(), eval_candidates.end());

  SubsetSearchResult best;
  best.objective = kInf;
  SubsetObjective::Swap sw;
  std::vector<double> cumulative;
  for (int restart = 0; restart < opt.restarts; ++restart) {
    const int budget = opt.budget / opt.restarts + (restart < opt.budget % opt.restarts ? 1 : 0);
    std::vector<int> S;
    for (int k : sampleWithoutReplacement(static_cast<int>(pool.size()), ns, rng))
      S.push_back(pool[static_cast<size_t>(k)]);
    std::fill(member.begin(), member.end(), 0);
    for (int r : S) member[static_cast<size_t>(r)] = 1;
    SubsetObjective::State st = objective.start(S);
    int used = 1, accepted = 0;
    bool weights_stale = true;
    double total = 0.0;
    while (used < budget && pool.size() > static_cast<size_t>(ns)) {
      if (weights_stale) {
        // Cumulative squared errors of the non-member evaluation candidates.
        cumulative.resize(eval_candidates.size());
        total = 0.0;
        for (size_t k = 0; k < eval_candidates.size(); ++k) {
          const int r = eval_candidates[k];
          if (!member[static_cast<size_t>(r)] && std::isfinite(st.J))
            total += st.err2[objective.evaluationPosition(r)];
          cumulative[k] = total;
        }
        weights_stale = false;
      }
      const int position = static_cast<int>(uniformIndex(rng, static_cast<std::uint64_t>(ns)));
      int row;
      if (total > 0.0 && (rng() & 1u)) {
        const double u = uniform01(rng) * total;
        const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), u);
        row = eval_candidates[static_cast<size_t>(std::min<std::ptrdiff_t>(
            it - cumulative.begin(), static_cast<std::ptrdiff_t>(cumulative.size()) - 1))];
        if (member[static_cast<size_t>(row)]) continue;  // only at u on a member's flat step
      } else {
        do {
          row = pool[uniformIndex(rng, pool.size())];
        } while (member[static_cast<size_t>(row)]);
      }
      objective.propose(st, position, row, sw);
      ++used;
      if (sw.J < st.J) {
        member[static_cast<size_t>(st.S[static_cast<size_t>(position)])] = 0;
        member[static_cast<size_t>(row)] = 1;
        objective.accept(st, sw);
        ++accepted;
        weights_stale = true;
      }
    }
    best.evaluations += used;
    if (st.J < best.objective) {
      best.objective = st.J;
      best.rows = st.S;
      best.accepted_swaps = accepted;
    }
  }
  if (!std::isfinite(best.objective))
    throw std::invalid_argument(
        "subset search: K_SS + N_s lambda I was never positive definite; raise lambda");
  std::sort(best.rows.begin(), best.rows.end());
  return best;
}

double ckmeMeanSquaredError(const Eigen::MatrixXd& Z_train, const Eigen::MatrixXd& P_train,
                            double input_length_scale, double lambda, const Eigen::MatrixXd& Z_eval,
                            const Eigen::MatrixXd& P_eval) {
  if (Z_eval.rows() < 1 || Z_eval.rows() != P_eval.rows())
    throw std::invalid_argument("CKME error: needs at least one evaluation row, Z and P alike");
  CkmeStepData d;
  d.Z = Z_train;
  d.P = P_train;
  d.input_length_scale = input_length_scale;
  const CkmeStep step(d, lambda);
  double sum = 0.0;
  for (Eigen::Index e = 0; e < Z_eval.rows(); ++e)
    sum += (P_eval.row(e).transpose() - step.meanOutput(Z_eval.row(e).transpose())).squaredNorm();
  return sum / static_cast<double>(Z_eval.rows());
}

double medianRandomSubsetMse(const Eigen::MatrixXd& Z, const Eigen::MatrixXd& P,
                             const std::vector<int>& pool, const std::vector<int>& test, int count,
                             const SubsetSearchOptions& opt) {
  requireValid(opt);
  if (count < 1) throw std::invalid_argument("random subsets: count must be at least 1");
  if (static_cast<int>(pool.size()) < opt.samples)
    throw std::invalid_argument("random subsets: the pool is smaller than N_s");
  std::mt19937_64 rng(opt.seed);
  const Eigen::MatrixXd Zt = selectRows(Z, test), Pt = selectRows(P, test);
  std::vector<double> mse;
  for (int k = 0; k < count; ++k) {
    std::vector<int> S;
    for (int j : sampleWithoutReplacement(static_cast<int>(pool.size()), opt.samples, rng))
      S.push_back(pool[static_cast<size_t>(j)]);
    mse.push_back(ckmeMeanSquaredError(selectRows(Z, S), selectRows(P, S), opt.input_length_scale,
                                       opt.lambda, Zt, Pt));
  }
  std::sort(mse.begin(), mse.end());
  const size_t h = mse.size() / 2;
  return mse.size() % 2 ? mse[h] : 0.5 * (mse[h - 1] + mse[h]);
}

}  // namespace drcmpc
