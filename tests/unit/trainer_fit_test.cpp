// The trainer's fitting math on simulated interaction (trainer/fixture_model.h): the GP
// likelihood's derivatives against central differences and its optimum, the training-point
// search against random subsets and its own objective recomputed independently, the held-out
// errors against constant velocity, the bootstrap radius against the explicit RKHS formula and
// its monotonicity in the confidence, and reproducibility (seeds, threads).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/predict/fitted_ckme.h"
#include "core/predict/rbf_kernel.h"
#include "core/risk/simplex_distance.h"
#include "trainer/ckme_fit.h"
#include "trainer/epsilon_bootstrap.h"
#include "trainer/fixture_model.h"
#include "trainer/gp_length_scale.h"
#include "trainer/subset_search.h"

namespace drcmpc::test {
namespace {

// 24 episodes of 4 s: about 900 pairs per step, small enough for a fast suite.
const std::vector<InteractionEpisode>& episodes() {
  static const std::vector<InteractionEpisode> e = [] {
    FixtureOptions o;
    o.episodes = 24;
    o.steps = 40;
    o.seed = 11;
    return simulateFixtureEpisodes(o);
  }();
  return e;
}

FitOptions smallFit() {
  FitOptions o;
  o.length_scale_points = 96;
  o.search_budget = 600;
  o.search_evaluation_points = 400;
  o.bootstrap_resamples = 100;
  o.bootstrap_contexts = 50;
  return o;
}

struct Fit {
  CkmeModel model;
  std::vector<StepFitReport> report;
};

Fit fit(const FitOptions& o, CkmeOutput output = CkmeOutput::ResidualCv) {
  CkmeFitSpec spec;
  spec.output = output;
  Fit f;
  f.model = fitCkmeModel(episodes(), spec, o, &f.report);
  return f;
}

// The default small fit, shared by the tests that only read it.
const Fit& baseFit() {
  static const Fit f = fit(smallFit());
  return f;
}

// Every 9th row of step i's dataset: a spread of contexts for the likelihood tests.
void likelihoodData(int i, Eigen::MatrixXd& Z, Eigen::MatrixXd& P) {
  const StepDataset ds = buildStepDataset(ContextSpec{}, i, episodes());
  std::vector<int> rows;
  for (int r = 0; r < ds.Z.rows(); r += 9) rows.push_back(r);
  Z = selectRows(ds.Z, rows);
  P = selectRows(ds.P, rows);
}

std::string thrownMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

void expectSameModel(const CkmeModel& a, const CkmeModel& b) {
  ASSERT_EQ(a.steps.size(), b.steps.size());
  for (size_t s = 0; s < a.steps.size(); ++s) {
    const CkmeStepData &x = a.steps[s], &y = b.steps[s];
    // Exact equality, entry by entry: the fits must be bit-identical.
    EXPECT_TRUE(x.Z == y.Z) << "step " << s + 1 << " Z";
    EXPECT_TRUE(x.P == y.P) << "step " << s + 1 << " P";
    EXPECT_EQ(x.input_length_scale, y.input_length_scale) << "step " << s + 1;
    EXPECT_EQ(x.output_length_scale, y.output_length_scale) << "step " << s + 1;
    EXPECT_EQ(x.epsilon, y.epsilon) << "step " << s + 1;
  }
}

TEST(GpLengthScale, DerivativesMatchCentralDifferences) {
  Eigen::MatrixXd Z, P;
  likelihoodData(5, Z, P);
  ASSERT_GE(Z.rows(), 60);
  const double h = 1e-5;
  double largest = 0.0;
  for (bool profile : {true, false}) {
    GpLengthScaleOptions o;
    o.profile_amplitudes = profile;
    for (double l : {0.7, 2.0, 6.0})
      for (double g : {1e-3, 5e-2}) {
        const GpMarginalLikelihood r = gpLogMarginalLikelihood(Z, P, l, g, o);
        auto L = [&](double ll, double gg) {
          return gpLogMarginalLikelihood(Z, P, ll, gg, o).value;
        };
        // d/dlog l: l -> l e^{+-h}; d/dlog g: g -> g e^{+-h}.
        const double fd_l = (L(l * std::exp(h), g) - L(l * std::exp(-h), g)) / (2 * h);
        const double fd_g = (L(l, g * std::exp(h)) - L(l, g * std::exp(-h))) / (2 * h);
        EXPECT_NEAR(r.d_log_length, fd_l, 1e-5 * (1.0 + std::abs(fd_l)))
            << "profile " << profile << " l " << l << " g " << g;
        EXPECT_NEAR(r.d_log_noise, fd_g, 1e-5 * (1.0 + std::abs(fd_g)))
            << "profile " << profile << " l " << l << " g " << g;
        largest = std::max({largest, std::abs(r.d_log_length), std::abs(r.d_log_noise)});
      }
  }
  EXPECT_GT(largest, 1.0) << "the derivatives should not all vanish";
}

TEST(GpLengthScale, OptimumBeatsHalfAndDoubleTheLengthScale) {
  for (int i : {3, 8}) {
    Eigen::MatrixXd Z, P;
    likelihoodData(i, Z, P);
    const LengthScaleFit f = maximiseGpMarginalLikelihood(Z, P);
    ASSERT_FALSE(f.fell_back_to_median);
    EXPECT_FALSE(f.at_grid_edge) << "step " << i;
    EXPECT_FALSE(f.noise_at_bound) << "step " << i;
    const double l = f.length_scale, g = f.noise_ratio;
    // The optimiser's value comes from the tridiagonal route; the dense Cholesky one must agree.
    const double L = gpLogMarginalLikelihood(Z, P, l, g).value;
    EXPECT_NEAR(f.log_marginal_likelihood, L, 1e-8 * std::abs(L)) << "step " << i;
    EXPECT_GT(L, gpLogMarginalLikelihood(Z, P, 0.5 * l, g).value) << "step " << i;
    EXPECT_GT(L, gpLogMarginalLikelihood(Z, P, 2.0 * l, g).value) << "step " << i;
    EXPECT_GT(L, gpLogMarginalLikelihood(Z, P, l, 0.5 * g).value) << "step " << i;
    EXPECT_GT(L, gpLogMarginalLikelihood(Z, P, l, 2.0 * g).value) << "step " << i;
    // A fixed noise is kept as given.
    GpLengthScaleOptions fixed;
    fixed.noise_ratio = 1e-3;
    EXPECT_EQ(maximiseGpMarginalLikelihood(Z, P, fixed).noise_ratio, 1e-3);
  }
}

TEST(GpLengthScale, DegenerateDataFallsBackToTheMedianHeuristic) {
  Eigen::MatrixXd Z, P;
  likelihoodData(4, Z, P);
  // Outputs that never vary carry no information on l.
  const LengthScaleFit zero = maximiseGpMarginalLikelihood(Z, Eigen::MatrixXd::Zero(Z.rows(), 2));
  EXPECT_TRUE(zero.fell_back_to_median);
  EXPECT_EQ(zero.length_scale, medianHeuristic(Z));
  // Neither do inputs that all coincide (K = 1 1^T for every l).
  const Eigen::MatrixXd same = Z.row(0).replicate(Z.rows(), 1);
  const LengthScaleFit flat = maximiseGpMarginalLikelihood(same, P);
  EXPECT_TRUE(flat.fell_back_to_median);
  EXPECT_EQ(flat.length_scale, kDegenerateLengthScale);
  // Ordinary data: the core's heuristic, unchanged.
  EXPECT_EQ(medianHeuristic(Z), medianHeuristicLengthScale(Z));
  // Rows {0, 0, 0, 0, 3}: 6 of the 10 pairs coincide, so the median squared distance is 0; the
  // 4 other pairs are 9 apart, so l = sqrt(0.5 * 9) = 2.1213.
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(5, 1);
  X(4, 0) = 3.0;
  EXPECT_NEAR(medianHeuristic(X), std::sqrt(4.5), 1e-15);
  EXPECT_EQ(medianHeuristic(Eigen::MatrixXd::Ones(4, 2)), kDegenerateLengthScale);
}

TEST(SubsetSearch, ObjectiveIsTheErrorOnTheRestOfTheEvaluationRows) {
  const StepDataset ds = buildStepDataset(ContextSpec{}, 6, episodes());
  std::vector<int> pool, evaluation;
  for (int r = 0; r < 600; ++r) pool.push_back(r);
  for (int r = 0; r < 600; r += 2) evaluation.push_back(r);  // inside the pool: S is excluded
  SubsetSearchOptions o;
  o.samples = 16;
  o.input_length_scale = 2.5;
  o.budget = 400;
  o.seed = 3;
  const SubsetSearchResult res = searchTrainingSubset(ds.Z, ds.P, pool, evaluation, o);
  ASSERT_EQ(res.rows.size(), 16u);
  EXPECT_EQ(res.evaluations, 400);
  EXPECT_GT(res.accepted_swaps, 0);
  // Recompute J(S) through the planner's operator, skipping the members of S.
  std::vector<int> rest;
  for (int r : evaluation)
    if (!std::binary_search(res.rows.begin(), res.rows.end(), r)) rest.push_back(r);
  const double J = ckmeMeanSquaredError(selectRows(ds.Z, res.rows), selectRows(ds.P, res.rows),
                                        o.input_length_scale, o.lambda, selectRows(ds.Z, rest),
                                        selectRows(ds.P, rest));
  EXPECT_NEAR(res.objective, J, 1e-9 * J);
  // It searched: J is below the median of random subsets scored on the same rows (which favours
  // them: they may contain some of those rows).
  EXPECT_LT(res.objective, medianRandomSubsetMse(ds.Z, ds.P, pool, rest, 20, o));
}

TEST(CkmeFit, SearchedSubsetBeatsRandomSubsetsAndConstantVelocityOnHeldOutEpisodes) {
  const Fit& f = baseFit();
  ASSERT_EQ(f.report.size(), 8u);
  std::printf("step pairs test   l_in   l_out   mse_selected mse_random_med mse_const_vel  eps\n");
  for (const StepFitReport& r : f.report)
    std::printf("%4d %5d %4d %6.3f %7.4f %13.6f %14.6f %13.6f %6.4f\n", r.i, r.pairs, r.test_pairs,
                r.input_length_scale, r.output_length_scale, r.mse_selected, r.mse_random_median,
                r.mse_constant_velocity, r.epsilon.value_or(-1.0));
  for (const StepFitReport& r : f.report) {
    EXPECT_GT(r.test_pairs, 0);
    EXPECT_LT(r.test_pairs, r.pairs);
    if (r.i == 1) {
      // One step ahead the bicycle model's position update is the constant-velocity prediction
      // itself, so every residual is exactly 0: zero-variance outputs, and every embedding is the
      // same point (epsilon 0). The output length scale is the declared ambiguity geometry.
      EXPECT_EQ(r.mse_constant_velocity, 0.0);
      EXPECT_EQ(r.mse_selected, 0.0);
      EXPECT_EQ(r.output_length_scale, FitOptions{}.ambiguity_length_scale);
      ASSERT_TRUE(r.epsilon.has_value());
      EXPECT_LT(*r.epsilon, 1e-12);
      continue;
    }
    EXPECT_LT(r.mse_selected, r.mse_random_median) << "step " << r.i;
    EXPECT_LT(r.mse_selected, r.mse_constant_velocity) << "step " << r.i;
    EXPECT_EQ(r.output_length_scale, FitOptions{}.ambiguity_length_scale) << "step " << r.i;
    ASSERT_TRUE(r.epsilon.has_value());
    EXPECT_GT(*r.epsilon, 0.0) << "step " << r.i;
  }
  // The model is what the planner loads: N_s rows per step, epsilon stored.
  for (const CkmeStepData& d : f.model.steps) {
    EXPECT_EQ(d.Z.rows(), 8);
    EXPECT_EQ(d.epsilon, f.report[static_cast<size_t>(d.i - 1)].epsilon);
  }
  EXPECT_NO_THROW(FittedCkme{f.model});
}

TEST(CkmeFit, PositionFormMeasuresTheSameConstantVelocityError) {
  // The same split in the position form: the constant-velocity error is recomputed from the
  // episodes there, and must be the residual form's, which is the residual itself.
  FitOptions o = smallFit();
  o.calibrate_epsilon = false;
  o.random_subsets = 0;
  const Fit pos = fit(o, CkmeOutput::Position);
  for (size_t s = 0; s < pos.report.size(); ++s) {
    EXPECT_DOUBLE_EQ(pos.report[s].mse_constant_velocity,
                     baseFit().report[s].mse_constant_velocity);
    EXPECT_TRUE(std::isnan(pos.report[s].mse_random_median));
    EXPECT_FALSE(pos.report[s].epsilon.has_value());
  }
  EXPECT_NO_THROW(FittedCkme{pos.model});
}

TEST(EpsilonBootstrap, DistanceIsTheRkhsDistanceOfTheRefittedEmbedding) {
  const CkmeModel& m = baseFit().model;
  const CkmeStepData& d = m.steps[5];
  const Eigen::Index ns = d.Z.rows();
  const StepDataset ds = buildStepDataset(ContextSpec{}, 6, episodes());
  const Eigen::MatrixXd contexts = ds.Z.middleRows(100, 7);
  // The paper's distance, between the embeddings themselves; the distribution centre's below.
  const EmbeddingBootstrap boot(d, m.lambda, m.output, contexts, DrCentre::Embedding);
  const EmbeddingBootstrap centred(d, m.lambda, m.output, contexts, DrCentre::Distribution);
  // The identity resample refits the same CKME.
  std::vector<int> identity(static_cast<size_t>(ns));
  for (int a = 0; a < ns; ++a) identity[static_cast<size_t>(a)] = a;
  EXPECT_LT(boot.distances(identity).maxCoeff(), 1e-9);
  // A resample with repeats, against sqrt(b^T K_Y b - 2 b^T K_YY' b' + b'^T K_Y' b') over the
  // original and the resampled outputs, each completed by its virtual residual-0 sample.
  const std::vector<int> r = {0, 0, 3, 5, 5, 5, 6, 7};
  ASSERT_EQ(static_cast<Eigen::Index>(r.size()), ns);
  CkmeStepData dr = d;
  for (int a = 0; a < ns; ++a) {
    dr.Z.row(a) = d.Z.row(r[static_cast<size_t>(a)]);
    dr.P.row(a) = d.P.row(r[static_cast<size_t>(a)]);
  }
  const Eigen::RowVectorXd got = boot.distances(r);
  const Eigen::RowVectorXd got_centred = centred.distances(r);
  // All samples: [Y; 0; Y'; 0], weights [beta; 1 - sum beta; -beta'; -(1 - sum beta')].
  Eigen::MatrixXd Y(2 * ns + 2, 2);
  Y << d.P, Eigen::RowVector2d::Zero(), dr.P, Eigen::RowVector2d::Zero();
  const Eigen::MatrixXd K = RbfKernel(d.output_length_scale).gram(Y);
  auto beta = [&](const CkmeStepData& s, const Eigen::VectorXd& z) {
    Eigen::MatrixXd A = RbfKernel(s.input_length_scale).gram(s.Z);
    A.diagonal().array() += static_cast<double>(ns) * m.lambda;
    Eigen::VectorXd k;
    RbfKernel(s.input_length_scale).vector(s.Z, z, k);
    return Eigen::VectorXd(A.ldlt().solve(k));
  };
  double largest = 0.0;
  for (Eigen::Index c = 0; c < contexts.rows(); ++c) {
    const Eigen::VectorXd b = beta(d, contexts.row(c).transpose());
    const Eigen::VectorXd b2 = beta(dr, contexts.row(c).transpose());
    Eigen::VectorXd w(2 * ns + 2);
    w << b, 1.0 - b.sum(), -b2, -(1.0 - b2.sum());
    const double expect = std::sqrt(std::max(w.dot(K * w), 0.0));
    EXPECT_NEAR(got[c], expect, 1e-7) << "context " << c;
    largest = std::max(largest, expect);
    // Around the distribution centre: each completed weight vector is first projected onto the
    // simplex (on its own samples), then the same RKHS distance.
    Eigen::VectorXd full(ns + 1), full2(ns + 1);
    full << b, 1.0 - b.sum();
    full2 << b2, 1.0 - b2.sum();
    Eigen::VectorXd wc(2 * ns + 2);
    wc << projectOntoSimplex(full), -projectOntoSimplex(full2);
    EXPECT_NEAR(got_centred[c], std::sqrt(std::max(wc.dot(K * wc), 0.0)), 1e-7) << "context " << c;
  }
  EXPECT_GT(largest, 1e-3) << "the resample should move the embedding";
}

TEST(EpsilonBootstrap, HigherConfidenceNeverGivesASmallerRadius) {
  const CkmeModel& m = baseFit().model;
  EpsilonBootstrapOptions o;
  o.resamples = 100;
  for (int i : {2, 5, 8}) {
    const CkmeStepData& d = m.steps[static_cast<size_t>(i - 1)];
    const Eigen::MatrixXd contexts =
        buildStepDataset(ContextSpec{}, i, episodes()).Z.bottomRows(40);
    constexpr double conf[3] = {0.5, 0.8, 0.95};
    double e[3];
    for (int k = 0; k < 3; ++k)
      e[k] = calibrateEpsilon(d, m.lambda, m.output, contexts, conf[k], o);
    std::printf("step %d: epsilon(0.5) = %.4f, epsilon(0.8) = %.4f, epsilon(0.95) = %.4f\n", i,
                e[0], e[1], e[2]);
    EXPECT_GT(e[0], 0.0) << "step " << i;
    EXPECT_LE(e[0], e[1]) << "step " << i;
    EXPECT_LE(e[1], e[2]) << "step " << i;
    EXPECT_LT(e[0], e[2]) << "step " << i << ": the distances should spread";
  }
  // The quantile is the inverse empirical CDF: of 1..10, conf 0.5 -> 5th, 0.95 -> ceil(9.5) =
  // 10th, 0.91 -> 10th; of 1..100, 0.07 -> 7th although 0.07 * 100 = 7.000000000000001.
  const Eigen::VectorXd ten = Eigen::VectorXd::LinSpaced(10, 10.0, 1.0);
  EXPECT_EQ(empiricalQuantile(ten, 0.5), 5.0);
  EXPECT_EQ(empiricalQuantile(ten, 0.95), 10.0);
  EXPECT_EQ(empiricalQuantile(ten, 0.91), 10.0);
  EXPECT_EQ(empiricalQuantile(ten, 1.0), 10.0);
  const Eigen::VectorXd hundred = Eigen::VectorXd::LinSpaced(100, 1.0, 100.0);
  EXPECT_EQ(empiricalQuantile(hundred, 0.07), 7.0);
  EXPECT_EQ(empiricalQuantile(hundred, 0.071), 8.0);
}

TEST(EpsilonBootstrap, FitWithHigherConfidenceStoresLargerRadii) {
  FitOptions o = smallFit();
  o.epsilon_confidence = 0.5;
  const Fit low = fit(o);
  for (size_t s = 0; s < low.report.size(); ++s) {
    ASSERT_TRUE(low.report[s].epsilon && baseFit().report[s].epsilon);
    EXPECT_LE(*low.report[s].epsilon, *baseFit().report[s].epsilon) << "step " << s + 1;
    // Everything else is drawn from its own stream: the subset does not depend on conf.
    EXPECT_TRUE(low.model.steps[s].Z == baseFit().model.steps[s].Z);
  }
}

TEST(CkmeFit, SameSeedSameModelDifferentSeedDifferentSubset) {
  const Fit again = fit(smallFit());
  expectSameModel(baseFit().model, again.model);
  FitOptions o = smallFit();
  o.seed = 2;
  const Fit other = fit(o);
  for (size_t s = 0; s < other.model.steps.size(); ++s)
    EXPECT_FALSE(other.model.steps[s].Z == baseFit().model.steps[s].Z)
        << "step " << s + 1 << " should choose another subset";
}

TEST(CkmeFit, TwoThreadsGiveTheModelOfOne) {
  FitOptions o = smallFit();
  o.threads = 2;
  std::vector<std::pair<int, int>> calls;
  CkmeFitSpec spec;
  std::vector<StepFitReport> report;
  const CkmeModel m = fitCkmeModel(episodes(), spec, o, &report,
                                   [&](int done, int total) { calls.emplace_back(done, total); });
  expectSameModel(baseFit().model, m);
  ASSERT_EQ(report.size(), baseFit().report.size());
  for (size_t s = 0; s < report.size(); ++s) {
    EXPECT_EQ(report[s].mse_selected, baseFit().report[s].mse_selected);
    EXPECT_EQ(report[s].mse_random_median, baseFit().report[s].mse_random_median);
  }
  ASSERT_EQ(calls.size(), 8u);
  for (size_t k = 0; k < calls.size(); ++k)
    EXPECT_EQ(calls[k], std::make_pair(static_cast<int>(k) + 1, 8));
}

TEST(CkmeFit, AThrowingProgressCallbackCancelsTheFit) {
  FitOptions o = smallFit();
  o.calibrate_epsilon = false;
  int calls = 0;
  EXPECT_THROW(fitCkmeModel(episodes(), CkmeFitSpec{}, o, nullptr,
                            [&](int, int) {
                              ++calls;
                              throw std::runtime_error("cancelled");
                            }),
               std::runtime_error);
  EXPECT_EQ(calls, 1);
}

TEST(CkmeFit, RejectsWhatCannotBeFittedWithTheReason) {
  const CkmeFitSpec spec;
  const std::vector<InteractionEpisode> one(episodes().begin(), episodes().begin() + 1);
  EXPECT_NE(thrownMessage([&] { fitCkmeModel(one, spec, smallFit()); }).find("at least 2 episodes"),
            std::string::npos);
  FitOptions big = smallFit();
  big.samples = 5000;
  big.search_evaluation_points = 6000;
  const std::string m = thrownMessage([&] { fitCkmeModel(episodes(), spec, big); });
  EXPECT_NE(m.find("step 1: "), std::string::npos) << m;
  EXPECT_NE(m.find("N_s + 1 = 5001"), std::string::npos) << m;
  FitOptions bad = smallFit();
  bad.lambda = 0.0;
  EXPECT_NE(thrownMessage([&] { fitCkmeModel(episodes(), spec, bad); }).find("lambda"),
            std::string::npos);
  std::vector<InteractionEpisode> broken = episodes();
  broken[3].obstacle.pop_back();
  EXPECT_NE(thrownMessage([&] { fitCkmeModel(broken, spec, smallFit()); }).find("episodes[3]"),
            std::string::npos);
}

}  // namespace
}  // namespace drcmpc::test
