#include "trainer/ckme_fit.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <iterator>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "trainer/epsilon_bootstrap.h"
#include "trainer/seed_stream.h"
#include "trainer/subset_search.h"

namespace drcmpc {
namespace {

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

void validateEpisodes(const std::vector<InteractionEpisode>& episodes) {
  if (episodes.size() < 2)
    fail("fitCkmeModel: needs at least 2 episodes (whole episodes are held out for testing), got " +
         std::to_string(episodes.size()));
  for (size_t e = 0; e < episodes.size(); ++e) {
    const auto& ep = episodes[e];
    const std::string f = "episodes[" + std::to_string(e) + "]";
    if (ep.ego.size() != ep.obstacle.size())
      fail(f + ": ego has " + std::to_string(ep.ego.size()) + " states, obstacle " +
           std::to_string(ep.obstacle.size()));
    for (size_t t = 0; t < ep.ego.size(); ++t)
      if (!ep.ego[t].allFinite() || !ep.obstacle[t].allFinite())
        fail(f + ": state " + std::to_string(t) + " is not finite");
  }
}

// `count` of `rows` (all of them if fewer), drawn without replacement, in ascending order so
// that sums over them do not depend on the draw order.
std::vector<int> subsample(const std::vector<int>& rows, int count, std::mt19937_64 rng) {
  if (static_cast<int>(rows.size()) <= count) return rows;
  std::vector<int> out;
  for (int k : sampleWithoutReplacement(static_cast<int>(rows.size()), count, rng))
    out.push_back(rows[static_cast<size_t>(k)]);
  std::sort(out.begin(), out.end());
  return out;
}

struct StepResult {
  CkmeStepData data;
  StepFitReport report;
};

StepResult fitStep(const std::vector<InteractionEpisode>& episodes, const CkmeFitSpec& spec,
                   const FitOptions& opt, const std::vector<char>& held_out, int i) {
  const ContextSpec cs = spec.contextSpec();
  const StepDataset ds = buildStepDataset(cs, i, episodes);
  // The constant-velocity error ||p_obs(i) - p_cv(i)|| is the residual form's output whatever
  // form is fitted; buildStepDataset's rows do not depend on the output form.
  Eigen::MatrixXd residual = ds.P;
  if (spec.output != CkmeOutput::ResidualCv) {
    ContextSpec rs = cs;
    rs.output = CkmeOutput::ResidualCv;
    residual = buildStepDataset(rs, i, episodes).P;
  }
  // Rows of episode e are consecutive, ego.size() - i of them (buildStepDataset's order).
  std::vector<int> pool, test;
  int row = 0;
  for (size_t e = 0; e < episodes.size(); ++e) {
    const int n = std::max(static_cast<int>(episodes[e].ego.size()) - i, 0);
    for (int k = 0; k < n; ++k) (held_out[e] ? test : pool).push_back(row++);
  }
  const int ns = opt.samples;
  if (test.empty())
    fail("the held-out episodes have no pairs (each needs more than " + std::to_string(i) +
         " states); raise test_fraction or use longer episodes");
  if (static_cast<int>(pool.size()) < ns + 1)
    fail(std::to_string(pool.size()) + " pairs outside the held-out episodes (of " +
         std::to_string(ds.Z.rows()) + "), need at least N_s + 1 = " + std::to_string(ns + 1) +
         " (N_s training points plus one to measure the error on)");

  StepResult out;
  StepFitReport& rep = out.report;
  rep.i = i;
  rep.pairs = static_cast<int>(ds.Z.rows());
  rep.test_pairs = static_cast<int>(test.size());

  const std::vector<int> scale_rows = subsample(
      pool, opt.length_scale_points, seededStream(opt.seed, SeedPurpose::LengthScaleSample, i));
  const LengthScaleFit scale = fitInputLengthScale(opt.input_scale, selectRows(ds.Z, scale_rows),
                                                   selectRows(ds.P, scale_rows));
  const double l_in = scale.length_scale;
  rep.gp_noise_ratio = scale.noise_ratio;

  SubsetSearchOptions so;
  so.samples = ns;
  so.lambda = opt.lambda;
  so.input_length_scale = l_in;
  so.restarts = opt.search_restarts;
  so.budget = opt.search_budget;
  so.seed = deriveSeed(opt.seed, SeedPurpose::Search, i);
  const std::vector<int> eval_rows =
      subsample(pool, opt.search_evaluation_points,
                seededStream(opt.seed, SeedPurpose::SearchEvaluationSample, i));
  const SubsetSearchResult chosen = searchTrainingSubset(ds.Z, ds.P, pool, eval_rows, so);

  CkmeStepData& d = out.data;
  d.i = i;
  d.Z = selectRows(ds.Z, chosen.rows);
  d.P = selectRows(ds.P, chosen.rows);
  d.input_length_scale = l_in;
  // The median heuristic, floored: MPC-driven obstacles often repeat the same output exactly
  // (an obstacle at its input bound moves the same way every time), and a median distance of
  // micrometres would make the output kernel a delta and every MMD radius near its maximum.
  // The declared ambiguity geometry (FitOptions::ambiguity_length_scale), else the floored
  // median heuristic.
  d.output_length_scale = opt.ambiguity_length_scale > 0.0
                              ? opt.ambiguity_length_scale
                              : std::max(medianHeuristic(d.P), opt.min_output_length_scale);
  rep.input_length_scale = d.input_length_scale;
  rep.output_length_scale = d.output_length_scale;

  const Eigen::MatrixXd Zt = selectRows(ds.Z, test), Pt = selectRows(ds.P, test);
  rep.mse_selected = ckmeMeanSquaredError(d.Z, d.P, l_in, opt.lambda, Zt, Pt);
  rep.mse_constant_velocity = selectRows(residual, test).rowwise().squaredNorm().mean();
  rep.mse_random_median = std::numeric_limits<double>::quiet_NaN();
  if (opt.random_subsets > 0) {
    SubsetSearchOptions ro = so;
    ro.seed = deriveSeed(opt.seed, SeedPurpose::RandomBaseline, i);
    rep.mse_random_median = medianRandomSubsetMse(ds.Z, ds.P, pool, test, opt.random_subsets, ro);
  }

  if (opt.calibrate_epsilon) {
    // Held-out for the CKME, but not the report's test episodes: those stay untouched.
    std::vector<int> unchosen;
    std::set_difference(pool.begin(), pool.end(), chosen.rows.begin(), chosen.rows.end(),
                        std::back_inserter(unchosen));
    const std::vector<int> ctx =
        subsample(unchosen, opt.bootstrap_contexts,
                  seededStream(opt.seed, SeedPurpose::BootstrapContexts, i));
    EpsilonBootstrapOptions bo;
    bo.resamples = opt.bootstrap_resamples;
    bo.seed = deriveSeed(opt.seed, SeedPurpose::Bootstrap, i);
    bo.centre = opt.epsilon_centre;
    d.epsilon = calibrateEpsilon(d, opt.lambda, spec.output, selectRows(ds.Z, ctx),
                                 opt.epsilon_confidence, bo);
    rep.epsilon = d.epsilon;
  }
  return out;
}

}  // namespace

bool FitOptions::isValid(std::string* error) const {
  auto bad = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (samples < 1) return bad("samples (N_s) must be at least 1");
  if (!(lambda > 0.0) || !std::isfinite(lambda)) return bad("lambda must be a positive number");
  if (length_scale_points < 2) return bad("length_scale_points must be at least 2");
  if (search_restarts < 1) return bad("search_restarts must be at least 1");
  if (search_budget < search_restarts)
    return bad("search_budget must be at least search_restarts (one evaluation each)");
  if (search_evaluation_points <= samples)
    return bad(
        "search_evaluation_points must exceed samples (N_s): the search measures its "
        "error on evaluation rows that are not training points");
  if (random_subsets < 0) return bad("random_subsets must be >= 0");
  if (!(ambiguity_length_scale >= 0.0) || !std::isfinite(ambiguity_length_scale))
    return bad("ambiguity_length_scale must be a finite number >= 0 (0: the median heuristic)");
  if (!(min_output_length_scale >= 0.0) || !std::isfinite(min_output_length_scale))
    return bad("min_output_length_scale must be a finite number >= 0");
  if (!(test_fraction > 0.0 && test_fraction < 1.0)) return bad("test_fraction must be in (0, 1)");
  if (bootstrap_resamples < 1) return bad("bootstrap_resamples must be at least 1");
  if (bootstrap_contexts < 1) return bad("bootstrap_contexts must be at least 1");
  if (!(epsilon_confidence > 0.0 && epsilon_confidence <= 1.0))
    return bad("epsilon_confidence must be in (0, 1]");
  if (threads < 1) return bad("threads must be at least 1");
  return true;
}

CkmeModel fitCkmeModel(const std::vector<InteractionEpisode>& episodes, const CkmeFitSpec& spec,
                       const FitOptions& options, std::vector<StepFitReport>* report,
                       std::function<void(int done, int total)> progress) {
  std::string error;
  if (!options.isValid(&error)) fail("FitOptions: " + error);
  if (spec.horizon < 1 || spec.horizon > 50) fail("CkmeFitSpec: horizon must be in [1, 50]");
  if (!(spec.dt > 0.0) || !std::isfinite(spec.dt)) fail("CkmeFitSpec: dt must be positive");
  validateEpisodes(episodes);

  // The held-out episodes: the same for every step, so that the report's steps are comparable.
  const auto E = static_cast<int>(episodes.size());
  const int n_test = std::clamp(static_cast<int>(std::lround(options.test_fraction * E)), 1, E - 1);
  std::vector<char> held_out(episodes.size(), 0);
  std::mt19937_64 split_rng = seededStream(options.seed, SeedPurpose::HeldOutSplit);
  for (int e : sampleWithoutReplacement(E, n_test, split_rng)) held_out[static_cast<size_t>(e)] = 1;

  const int N = spec.horizon;
  std::vector<StepResult> results(static_cast<size_t>(N));
  std::vector<std::exception_ptr> errors(static_cast<size_t>(N));
  std::atomic<int> next{1};
  std::mutex progress_mutex;
  int done = 0;
  std::exception_ptr progress_error;  // a throwing callback cancels the remaining steps
  auto worker = [&] {
    for (int i = next++; i <= N; i = next++) {
      try {
        results[static_cast<size_t>(i - 1)] = fitStep(episodes, spec, options, held_out, i);
      } catch (const std::invalid_argument& e) {
        errors[static_cast<size_t>(i - 1)] = std::make_exception_ptr(
            std::invalid_argument("step " + std::to_string(i) + ": " + e.what()));
      } catch (...) {
        errors[static_cast<size_t>(i - 1)] = std::current_exception();
      }
      const std::lock_guard lock(progress_mutex);
      ++done;
      if (!progress || progress_error) continue;
      try {
        progress(done, N);
      } catch (...) {
        progress_error = std::current_exception();
        next = N + 1;
      }
    }
  };
  const int threads = std::min(options.threads, N);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (progress_error) std::rethrow_exception(progress_error);
  // The first failing step's error, whichever thread met it first.
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);

  CkmeModel m;
  m.name = "trained";
  m.version = 1;
  m.horizon = N;
  m.dt = spec.dt;
  m.frame = spec.frame;
  m.output = spec.output;
  m.context = spec.context;
  m.lambda = options.lambda;
  if (report) report->clear();
  for (auto& r : results) {
    m.steps.push_back(std::move(r.data));
    if (report) report->push_back(r.report);
  }
  m.validate();
  return m;
}

}  // namespace drcmpc
