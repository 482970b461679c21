#include "oracle.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <sstream>

#include "ckme_oracle.h"
#include "io/model_json.h"
#include "worst_case.h"

namespace drcmpc::oracle {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

struct Failure {
  std::string why;
};

void require(bool condition, const std::string& why) {
  if (!condition) throw Failure{why};
}

// K less all but its r leading eigen-directions (eigenvalues >= rel_tol of the largest, at most
// max_rank, at least one): the Gram matrix of the planner's features.
Eigen::MatrixXd truncatedGram(const Eigen::MatrixXd& K, double rel_tol, int max_rank) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(K);
  const Eigen::VectorXd& s = es.eigenvalues();  // ascending
  const Eigen::Index m = K.rows();
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(m, m);
  for (Eigen::Index k = 0; k < std::min<Eigen::Index>(m, max_rank); ++k) {
    const Eigen::Index j = m - 1 - k;
    if (k > 0 && s[j] < rel_tol * s[m - 1]) break;
    T += std::max(s[j], 0.0) * es.eigenvectors().col(j) * es.eigenvectors().col(j).transpose();
  }
  return T;
}

// The cells of a reported support, with half-widths recovered from the grid they form
// (docs/robustness.md: a regular grid over R_i within a window, cells of side <= spacing; a
// dimension with a single cell spans the box, whose extent is then below the window).
struct Cell {
  Eigen::Vector2d centre, half;
};

std::vector<Cell> recoverCells(const std::vector<Eigen::Vector2d>& centres, const Box& box,
                               const OracleConfig& config, const std::string& where) {
  std::vector<Cell> cells;
  if (centres.empty()) return cells;
  Eigen::Vector2d half;
  for (int d = 0; d < 2; ++d) {
    std::vector<double> values;
    for (const Eigen::Vector2d& c : centres) values.push_back(c[d]);
    std::sort(values.begin(), values.end());
    std::vector<double> unique;
    for (double v : values)
      if (unique.empty() || v - unique.back() > 1e-9) unique.push_back(v);
    if (unique.size() == 1) {
      half[d] = 0.5 * (box.hi[d] - box.lo[d]);
      require(std::abs(unique[0] - 0.5 * (box.lo[d] + box.hi[d])) <= kSupportTolerance,
              where + ": a single cell column is not centred on the reachable box");
    } else {
      half[d] = 0.5 * (unique[1] - unique[0]);
      for (size_t k = 1; k < unique.size(); ++k)
        require(std::abs(unique[k] - unique[k - 1] - 2.0 * half[d]) <= kSupportTolerance,
                where + ": the cells do not form a regular grid");
      require(2.0 * half[d] * static_cast<double>(unique.size()) <=
                  2.0 * config.grid_window + kSupportTolerance,
              where + ": the cells cover more than the window");
    }
    require(2.0 * half[d] <= config.grid_spacing + kSupportTolerance,
            where + ": a cell is wider than the grid spacing");
  }
  for (const Eigen::Vector2d& c : centres) {
    const Cell cell{c, half};
    for (int d = 0; d < 2; ++d)
      require(c[d] - half[d] >= box.lo[d] - kSupportTolerance &&
                  c[d] + half[d] <= box.hi[d] + kSupportTolerance,
              where + ": cell (" + num(c[0]) + ", " + num(c[1]) +
                  ") reaches outside the oracle's reachable box");
    cells.push_back(cell);
  }
  return cells;
}

double cellLoss(const Eigen::Vector2d& p, const Cell& cell, double d_safe) {
  double d2 = 0.0;
  for (int d = 0; d < 2; ++d) {
    const double out = std::abs(p[d] - cell.centre[d]) - cell.half[d];
    if (out > 0.0) d2 += out * out;
  }
  return d_safe - d2;
}

void checkShapeDynamicsBounds(const PlanRequest& req, const OracleConfig& c,
                              const PlanResponse& r) {
  const size_t N = static_cast<size_t>(c.horizon);
  require(r.controls.size() == N && r.states.size() == N + 1,
          "shape: " + std::to_string(r.controls.size()) + " controls and " +
              std::to_string(r.states.size()) + " states for horizon " + std::to_string(N));
  require(r.states[0] == req.ego, "x(0) differs from the request's ego state");
  const std::vector<State> sim = resimulate(req.ego, r.controls, c.dt, c.wheelbase);
  const char* names[] = {"px", "py", "theta", "v"};
  for (size_t k = 1; k <= N; ++k)
    for (int j = 0; j < 4; ++j) {
      const double gap = std::abs(r.states[k][j] - sim[k][j]);
      require(gap <= kDynamicsTolerance, "dynamics: x(" + std::to_string(k) + ")." + names[j] +
                                             " is " + num(gap) +
                                             " off the oracle's re-simulation of the controls");
    }
  for (size_t k = 0; k < N; ++k)
    for (int j = 0; j < 2; ++j) {
      const double u = r.controls[k][j];
      require(u >= c.control_lo[j] - kBoundTolerance && u <= c.control_hi[j] + kBoundTolerance,
              "bounds: u(" + std::to_string(k) + ")." + (j == 0 ? "a" : "delta") + " = " + num(u) +
                  " outside [" + num(c.control_lo[j]) + ", " + num(c.control_hi[j]) + "]");
    }
  Eigen::Vector4d lo = c.state_lo, hi = c.state_hi;
  // py(1) follows from x(0) alone; the box is widened to hold it (docs/problem.md section 2.2).
  const double py1 = req.ego[1] + c.dt * req.ego[3] * std::sin(req.ego[2]);
  lo[1] = std::min(lo[1], py1);
  hi[1] = std::max(hi[1], py1);
  for (size_t k = 1; k <= N; ++k)
    for (int j = 0; j < 4; ++j) {
      const double x = r.states[k][j];
      require(x >= lo[j] - kBoundTolerance && x <= hi[j] + kBoundTolerance,
              "bounds: x(" + std::to_string(k) + ")." + names[j] + " = " + num(x) + " outside [" +
                  num(lo[j]) + ", " + num(hi[j]) + "]");
    }
}

double requestedEpsilon(const CkmeModel& model, const PlanRequest& req, const OracleConfig& c,
                        int i) {
  if (req.epsilon_from_model) {
    const auto& e = model.steps[static_cast<size_t>(i - 1)].epsilon;
    require(e.has_value(), "the request asks for the model's epsilon, the model has none");
    return *e;
  }
  return req.epsilon.value_or(c.epsilon);
}

// allowance: what a softened plan's rows may exceed the hard promise by (max_slack / alpha).
void checkDrStep(const CkmeModel& model, const PlanRequest& req, const OracleConfig& c,
                 const PlanResponse& r, size_t o, int i, const Eigen::VectorXd& beta,
                 const Eigen::Vector2d& base, double allowance, OracleVerdict& v) {
  const std::string where = "DR: obstacle " + std::to_string(o) + " step " + std::to_string(i);
  const CkmeStepData& st = model.steps[static_cast<size_t>(i - 1)];
  const bool virtual_sample = model.output == CkmeOutput::ResidualCv;
  const double d_safe = req.d_safe.value_or(c.d_safe), alpha = req.alpha.value_or(c.alpha);
  const Eigen::Vector2d p = r.states[static_cast<size_t>(i)].head<2>();

  // The support: the samples (absolute), the virtual sample, then any cells.
  std::vector<Eigen::Vector2d> points;
  for (Eigen::Index j = 0; j < st.P.rows(); ++j) points.push_back(base + st.P.row(j).transpose());
  if (virtual_sample) points.push_back(base);
  const Eigen::Index samples = static_cast<Eigen::Index>(points.size());
  Eigen::VectorXd weights(samples);
  weights.head(beta.size()) = beta;
  if (virtual_sample) weights[samples - 1] = 1.0 - beta.sum();
  const Eigen::VectorXd centre =
      c.centre_distribution ? projectOntoScaledSimplex(weights, 1.0) : weights;

  std::vector<Cell> cells;
  const bool reported = r.obstacles[o].support.size() == static_cast<size_t>(c.horizon);
  // Whether the oracle sees the planner's whole support (a reachable one needs the report).
  const bool whole_support = reported || !c.support_reachable;
  if (reported) {
    const StepSupport& s = r.obstacles[o].support[static_cast<size_t>(i - 1)];
    require(s.samples.size() == static_cast<size_t>(samples),
            where + ": the reported support has " + std::to_string(s.samples.size()) +
                " samples, the oracle " + std::to_string(samples));
    for (Eigen::Index j = 0; j < samples; ++j)
      require((s.samples[static_cast<size_t>(j)] - points[static_cast<size_t>(j)]).norm() <=
                  kPredictionTolerance,
              where + ": reported sample " + std::to_string(j) + " is " +
                  num((s.samples[static_cast<size_t>(j)] - points[static_cast<size_t>(j)]).norm()) +
                  " m from the oracle's");
    for (Eigen::Index j = 0; j < samples && static_cast<size_t>(j) < s.weights.size(); ++j)
      require(std::abs(s.weights[static_cast<size_t>(j)] - centre[j]) <= 1e-6,
              where + ": the reported centre's weight " + std::to_string(j) + " is " +
                  num(s.weights[static_cast<size_t>(j)]) + ", the oracle's " + num(centre[j]));
    if (c.support_reachable) {
      const std::string& cls = req.obstacles[o].obstacle_class.empty()
                                   ? c.default_class
                                   : req.obstacles[o].obstacle_class;
      const auto limits = c.classes.find(cls);
      require(limits != c.classes.end(), where + ": the oracle knows no class '" + cls + "'");
      const Box box = reachableBoxes(req.obstacles[o].state, limits->second, c.dt,
                                     c.horizon)[static_cast<size_t>(i - 1)];
      require(s.has_box, where + ": the reachable support reports no box");
      require((s.box_lo - box.lo).cwiseAbs().maxCoeff() <= kSupportTolerance &&
                  (s.box_hi - box.hi).cwiseAbs().maxCoeff() <= kSupportTolerance,
              where + ": the reported reachable box [" + num(s.box_lo[0]) + ", " +
                  num(s.box_hi[0]) + "] x [" + num(s.box_lo[1]) + ", " + num(s.box_hi[1]) +
                  "] differs from the oracle's [" + num(box.lo[0]) + ", " + num(box.hi[0]) +
                  "] x [" + num(box.lo[1]) + ", " + num(box.hi[1]) + "]");
      cells = recoverCells(s.cells, box, c, where);
    }
  }
  const Eigen::Index m = samples + static_cast<Eigen::Index>(cells.size());
  Eigen::MatrixXd X(m, 2);
  Eigen::VectorXd l(m), cw = Eigen::VectorXd::Zero(m);
  double rho = 0.0;
  for (Eigen::Index j = 0; j < samples; ++j) {
    X.row(j) = points[static_cast<size_t>(j)].transpose();
    l[j] = d_safe - (p - points[static_cast<size_t>(j)]).squaredNorm();
  }
  cw.head(samples) = centre;
  for (size_t k = 0; k < cells.size(); ++k) {
    const Eigen::Index j = samples + static_cast<Eigen::Index>(k);
    X.row(j) = cells[k].centre.transpose();
    l[j] = c.cell_losses ? cellLoss(p, cells[k], d_safe)
                         : d_safe - (p - cells[k].centre).squaredNorm();
    rho = std::max(rho, cells[k].half.norm());
  }

  const double eps = requestedEpsilon(model, req, c, i);
  require(r.epsilon.size() == static_cast<size_t>(c.horizon) &&
              std::abs(r.epsilon[static_cast<size_t>(i - 1)] - eps) <= 1e-12,
          where + ": the reported epsilon is not the requested " + num(eps));
  require(r.epsilon_effective.size() > o &&
              r.epsilon_effective[o].size() == static_cast<size_t>(c.horizon),
          where + ": no epsilon_effective reported");
  const double effective = r.epsilon_effective[o][static_cast<size_t>(i - 1)];
  require(effective >= eps - 1e-12, where + ": epsilon_effective " + num(effective) +
                                        " is below the requested radius " + num(eps));
  double radius = effective;
  if (!cells.empty() && c.grid_margin) {
    const double length = st.output_length_scale;
    radius += std::sqrt(std::max(0.0, 2.0 - 2.0 * std::exp(-rho * rho / (2.0 * length * length))));
  }

  WorstCaseInput in;
  in.l = l;
  in.c = cw;
  in.K = rbfGram(X, st.output_length_scale);
  in.epsilon = radius;
  in.alpha = alpha;
  const WorstCaseResult w = worstCaseCvar(in);
  WorstCaseInput in_features = in;
  in_features.K =
      truncatedGram(in.K, c.feature_rel_tol,
                    cells.empty() ? c.feature_max_rank : std::max(c.feature_max_rank, 20));
  const WorstCaseResult wf = worstCaseCvar(in_features);

  require(r.risk.size() > o && r.risk[o].size() == static_cast<size_t>(c.horizon),
          where + ": no DR bound reported");
  const double B = r.risk[o][static_cast<size_t>(i - 1)];
  v.dr.push_back({static_cast<int>(o), i, radius, w.lower, w.upper, wf.lower, wf.upper, B,
                  static_cast<int>(m), !cells.empty(), w.inner_iterations + wf.inner_iterations});
  if (!std::isfinite(B)) {
    // -inf: the planner found no distribution in its ball (the paper's radius around a signed
    // centre, where that is allowed): the oracle must find none in that ball either.
    require(!c.centre_distribution && B < 0 && wf.lower == -kInf,
            where + ": reported bound " + num(B) +
                " but the oracle found a distribution in the ball with CVaR " + num(wf.lower));
    return;
  }
  const double safe = kDrSafetyTolerance + allowance;
  require(w.lower <= safe, where + ": the oracle's worst case CVaR " + num(w.lower) +
                               " m^2 (radius " + num(radius) + ", " + std::to_string(m) +
                               " support points, dual bound " + num(w.upper) + ") is above " +
                               num(safe) + ": not safe");
  if (!whole_support) {
    // The reachable support without its report: the oracle knows the samples' part only. The
    // kernel's ball on that sub-support lies inside the kernel's ball on the whole support, so
    // its worst case still bounds the true one from below (the two checks above and this one);
    // the features' ball of a sub-support has other features, so it bounds nothing.
    require(B >= w.lower - kDrBoundTolerance,
            where + ": the reported bound " + num(B) + " m^2 is below the CVaR " + num(w.lower) +
                " of a distribution the oracle found in the kernel's ball: it does not bound");
    return;
  }
  // The planner's own set, the features' ball, holds the kernel's: its worst case must be safe
  // too (this also covers a kernel ball that holds no distribution around a signed centre).
  require(wf.lower <= safe, where + ": the oracle's worst case CVaR over the features' ball " +
                                num(wf.lower) + " m^2 (radius " + num(radius) + ") is above " +
                                num(safe) + ": not safe");
  require(B >= wf.lower - kDrBoundTolerance,
          where + ": the reported bound " + num(B) + " m^2 is below the CVaR " + num(wf.lower) +
              " of a distribution the oracle found in the ball: it does not bound");
  require(B <= wf.upper + kDrTightnessTolerance,
          where + ": the reported bound " + num(B) + " m^2 is above the oracle's dual bound " +
              num(wf.upper) + " of the worst case over the features' ball (primal " +
              num(wf.lower) + "): it is looser than its definition");
}

void check(const CkmeModel* model, const PlanRequest& req, const OracleConfig& c,
           const PlanResponse& r, OracleVerdict& v) {
  const bool soft = r.status == PlanStatus::SolvedSoft;
  require(oracleChecks(r.status), std::string("status ") + toString(r.status) +
                                      ": only solved and solved_soft plans are checked");
  // A softened plan keeps the hard promise up to its slack (docs/api.md): each point row within
  // max_slack [m^2], each DR bound within max_slack / alpha.
  require(!soft || (std::isfinite(r.max_slack) && r.max_slack >= 0.0),
          "solved_soft: max_slack " + num(r.max_slack) + " is not a finite slack");
  const double slack = soft ? r.max_slack : 0.0;
  checkShapeDynamicsBounds(req, c, r);
  const bool nmpc = req.planner == "nmpc", dr = req.planner == "drcmpc";
  require(nmpc || model, req.planner + " needs the model");
  require(r.obstacles.size() == req.obstacles.size(),
          "the response has " + std::to_string(r.obstacles.size()) + " obstacles, the request " +
              std::to_string(req.obstacles.size()));
  if (model)
    require(model->horizon == c.horizon && static_cast<int>(model->steps.size()) == c.horizon,
            "the model's horizon differs from the planner's");
  const double d_safe = req.d_safe.value_or(c.d_safe);
  v.obstacles = static_cast<int>(req.obstacles.size());
  if (dr) require(r.risk.size() == req.obstacles.size(), "DR: one row of bounds per obstacle");
  for (size_t o = 0; o < req.obstacles.size(); ++o) {
    const State& ob = req.obstacles[o].state;
    require(r.obstacles[o].predicted.size() == static_cast<size_t>(c.horizon),
            "obstacle " + std::to_string(o) + ": wrong number of predictions");
    std::vector<Eigen::Vector2d> own;
    for (int i = 1; i <= c.horizon; ++i) {
      const std::string where = "obstacle " + std::to_string(o) + " step " + std::to_string(i);
      Eigen::Vector2d q;
      Eigen::VectorXd beta;
      Eigen::Vector2d base;
      if (nmpc) {
        q = ob.head<2>() + i * c.dt * ob[3] * Eigen::Vector2d(std::cos(ob[2]), std::sin(ob[2]));
      } else {
        beta = ckmeWeights(*model, i, ckmeContext(*model, i, r.states, ob));
        base = ckmeBase(*model, i, req.ego, ob);
        q = base + model->steps[static_cast<size_t>(i - 1)].P.transpose() * beta;
      }
      own.push_back(q);
      const double off = (r.obstacles[o].predicted[static_cast<size_t>(i - 1)] - q).norm();
      require(off <= kPredictionTolerance,
              where + ": the reported prediction is " + num(off) + " m from the oracle's");
      if (dr) {
        checkDrStep(*model, req, c, r, o, i, beta, base, slack / req.alpha.value_or(c.alpha), v);
      } else {
        const double d2 = (r.states[static_cast<size_t>(i)].head<2>() - q).squaredNorm();
        require(d2 >= d_safe - slack - kPointSafetyTolerance,
                where + ": squared distance " + num(d2) +
                    " m^2 to the oracle's prediction is below d_safe " + num(d_safe) +
                    (soft ? " less the slack " + num(slack) : std::string()));
      }
    }
    v.predicted.push_back(std::move(own));
  }
}

std::mutex tally_mutex;
OracleTally tally;

void record(const PlanRequest& req, bool soft, const OracleVerdict& v) {
  std::lock_guard<std::mutex> lock(tally_mutex);
  ++tally.checked;
  if (soft) ++tally.soft;
  ++tally.by_planner[req.planner];
  ++tally.by_obstacles[std::min(static_cast<int>(req.obstacles.size()), 4)];
  if (!v.ok) {
    ++tally.failed;
    if (tally.firstFailure.empty()) tally.firstFailure = req.request_id + ": " + v.why;
  }
}

}  // namespace

OracleVerdict inspectPlan(const CkmeModel* model, const PlanRequest& request,
                          const OracleConfig& config, const PlanResponse& response) {
  OracleVerdict v;
  try {
    check(model, request, config, response, v);
  } catch (const Failure& f) {
    v.ok = false;
    v.why = f.why;
  }
  return v;
}

OracleVerdict checkSolvedPlan(const CkmeModel* model, const PlanRequest& request,
                              const OracleConfig& config, const PlanResponse& response) {
  OracleVerdict v = inspectPlan(model, request, config, response);
  record(request, response.status == PlanStatus::SolvedSoft, v);
  return v;
}

OracleVerdict checkSolvedPlan(const std::string& model_file, const PlanRequest& request,
                              const OracleConfig& config, const PlanResponse& response) {
  const CkmeModel model = loadModelFile(model_file);
  return checkSolvedPlan(&model, request, config, response);
}

OracleTally oracleTally() {
  std::lock_guard<std::mutex> lock(tally_mutex);
  return tally;
}

std::string oracleSummary() {
  const OracleTally t = oracleTally();
  std::ostringstream s;
  s << "oracle: " << t.checked << " solved plans checked (" << t.soft << " of them solved_soft), "
    << t.failed << " failed";
  if (t.checked > 0) {
    s << " (";
    bool first = true;
    for (const auto& [planner, n] : t.by_planner) {
      s << (first ? "" : ", ") << planner << " " << n;
      first = false;
    }
    s << "; obstacles";
    for (const auto& [n_obs, n] : t.by_obstacles)
      s << " " << n_obs << (n_obs == 4 ? "+" : "") << ": " << n;
    s << ")";
  }
  if (!t.firstFailure.empty()) s << "; first failure: " << t.firstFailure;
  return s.str();
}

void appendTallyToLedger(const std::string& program) {
  const char* path = std::getenv("DRCMPC_ORACLE_LEDGER");
  const OracleTally t = oracleTally();
  if (path == nullptr || *path == '\0' || t.checked == 0) return;
  std::ostringstream line;
  line << program << '\t' << t.checked << '\t' << t.failed << '\t' << t.soft << '\t';
  bool first = true;
  for (const auto& [planner, n] : t.by_planner) {
    line << (first ? "" : ",") << planner << ':' << n;
    first = false;
  }
  line << '\t';
  first = true;
  for (const auto& [n_obs, n] : t.by_obstacles) {
    line << (first ? "" : ",") << n_obs << ':' << n;
    first = false;
  }
  line << '\n';
  const std::string text = line.str();
  const int fd = ::open(path, O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  // A ledger that cannot be written loses the suite's count, not a test's result: say so and go on.
  if (fd < 0 || ::write(fd, text.data(), text.size()) != static_cast<ssize_t>(text.size()))
    std::fprintf(stderr, "oracle: could not append to the ledger %s\n", path);
  if (fd >= 0) ::close(fd);
}

}  // namespace drcmpc::oracle
