#pragma once
// One obstacle's safety constraint as the planner sees it: an NLP constraint set (core/ocp/nlp.h,
// values, bounds, exact Jacobian and Hessian blocks) plus what the planner needs of it between
// solves. A Problem (core/planner/problem.h) holds one SafetySet per obstacle and never asks which
// kind it is; a SafetyKind says which set guards every obstacle of a planner and what the NLP and
// the response need of that choice. The kinds today:
//
//   point rows       NMPC, CMPC: ||p(i) - q_i||^2 >= d_safe        (core/planner/point_safety_set.cpp)
//   lifted DR rows   DRCMPC: the certificate (w, t, g0) in the NLP  (core/planner/lifted_dr_set.cpp)
//   condensed DR     DRCMPC: one smoothed certificate row per step  (core/planner/condensed_dr_set.cpp)
//
// makeSafetyKind (core/planner/safety_kinds.cpp) is the one place that chooses among them: a new
// kind is one file implementing both interfaces and one line there (docs/design.md, "How to add a
// safety constraint").
#include <Eigen/Dense>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/ocp/nlp.h"
#include "core/ocp/ocp_layout.h"
#include "core/planner/plan_check.h"
#include "core/planner/plan_types.h"
#include "core/planner/planner.h"
#include "core/planner/planner_config.h"
#include "core/predict/fitted_ckme.h"
#include "core/predict/obstacle_predictor.h"
#include "core/solver/solver_options.h"

namespace drcmpc {

// One request's parameters of one obstacle's set, for one solve.
struct SafetyParameters {
  double d_safe = 0.5;          // [m^2] the squared safety distance
  double alpha = 0.1;           // CVaR level in (0, 1) (DR sets)
  Eigen::VectorXd epsilon;      // MMD radius per step i = 1..N, this obstacle's (DR sets)
  double smoothing_gap = 1e-3;  // [m^2] condensed DR rows: the smoothed bound's largest excess
  bool report_support = false;  // DR sets: report the support per step (PlanRequest)
};

class SafetySet : public ConstraintSet {
 public:
  // One obstacle's row of a per-obstacle, per-step matrix.
  using DistanceRow = Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>>;
  // Before every solve: the request's parameters.
  virtual void setParameters(const SafetyParameters& parameters) = 0;
  // A cold start: the set's own variables in x, given the positions already there.
  virtual void initialGuess(Eigen::VectorXd& x) const { (void)x; }
  // Any start (cold or shifted warm): whatever stays fixed during the solve and depends on the
  // start plan x and the obstacle as observed (the reachable support's cells).
  virtual void prepareStart(const Eigen::VectorXd& x, const ObstacleObservation& obstacle) {
    (void)x;
    (void)obstacle;
  }
  // The row (0-based, in this set) whose upper bound step i's soft slack sigma_i relaxes.
  virtual int slackRow(int i) const = 0;
  // Warm starts shift the solution by one step: successor[offset + r] for each of this set's
  // rows r, the row holding r's role one step later (the identity is already written).
  virtual void rowSuccessors(int offset, std::vector<int>& successor) const = 0;
  // Forget what the set keeps between solves (inner warm starts): a plan then depends on its
  // request alone.
  virtual void resetWarmStart() {}
  // Per step, the MMD distance from the CKME embedding at plan x to the nearest distribution
  // (core/risk/simplex_distance.h): what the radius must grow by for the ball to reach one.
  // Sets without a ball write zeros.
  virtual void distanceToDistributions(const Eigen::VectorXd& x, DistanceRow distance) const {
    (void)x;
    distance.setZero();
  }
  // The response at solution x, solved with `parameters` (their epsilon the radius the rows
  // used): this obstacle's rows of the DR fields (risk, epsilon_effective, dr_support_margin).
  virtual void report(const Eigen::VectorXd& x, const SafetyParameters& parameters,
                      PlanResponse& out) {
    (void)x;
    (void)parameters;
    (void)out;
  }
  // The exact certified bound at step i of plan x alone, as report() writes it into `risk`
  // (the solve ladder's test of whether x(0) already violates a step-1 row, without the rest of
  // the report); -inf for sets without a bound.
  virtual double exactBound(const Eigen::VectorXd& x, const SafetyParameters& parameters, int i) {
    (void)x;
    (void)parameters;
    (void)i;
    return -std::numeric_limits<double>::infinity();
  }
  // The plan check's rules for this obstacle at solution x (plan_check.h): the hard problem's
  // (slacks ignored) or the soft one's (each row within its slack).
  virtual void addRules(const Eigen::VectorXd& x, const SafetyParameters& parameters, bool hard,
                        PlanRules& rules) const = 0;
};

// A SafetySet over existing rows: forwards the constraint-set calls to `rows_`, so that a kind
// adds only the planner's hooks.
template <class Rows>
class SafetySetOver : public SafetySet {
 public:
  template <class... Args>
  explicit SafetySetOver(Args&&... args) : rows_(std::forward<Args>(args)...) {}
  std::string name() const override { return rows_.name(); }
  int rows() const override { return rows_.rows(); }
  void bounds(Eigen::Ref<Eigen::VectorXd> lo, Eigen::Ref<Eigen::VectorXd> hi) const override {
    rows_.bounds(lo, hi);
  }
  void values(const Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> g) const override {
    rows_.values(x, g);
  }
  void jacobianStructure(std::vector<SparseEntry>& out) const override {
    rows_.jacobianStructure(out);
  }
  void jacobianValues(const Eigen::VectorXd& x, double* vals) const override {
    rows_.jacobianValues(x, vals);
  }
  void hessianStructure(std::vector<SparseEntry>& out) const override {
    rows_.hessianStructure(out);
  }
  void hessianValues(const Eigen::VectorXd& x, const Eigen::Ref<const Eigen::VectorXd>& lambda,
                     double* vals) const override {
    rows_.hessianValues(x, lambda, vals);
  }
  const Rows& constraintRows() const { return rows_; }

 protected:
  Rows rows_;
};

// Which set guards every obstacle of one planner, and what the NLP and the response need of it.
class SafetyKind {
 public:
  virtual ~SafetyKind() = default;
  // The predictor of each obstacle (shared by the hard and the soft problem).
  virtual std::unique_ptr<ObstaclePredictor> makePredictor() const = 0;
  // Obstacle o's set in a problem of layout `layout`, over the predictor makePredictor() made.
  virtual std::unique_ptr<SafetySet> makeSet(const OcpLayout& layout, int obstacle,
                                             const ObstaclePredictor& predictor) const = 0;
  // Decision variables the sets add per obstacle and step, as OcpLayout's DR block ranks
  // (empty: none).
  virtual std::vector<int> blockRanks() const { return {}; }
  // The solver options of this kind's problems, from the planner's.
  virtual SolverOptions solverOptions(const SolverOptions& planner) const { return planner; }
  // The solve ladder's policies for this kind (core/planner/solve_ladder.h). The radius: the
  // smallest one the rows accept, and whether (and by how much of the distance from the CKME
  // embedding to the distributions) it is widened so that the MMD ball reaches a distribution.
  virtual double minimumRadius() const { return 0.0; }
  virtual bool widensRadius() const { return false; }
  virtual double wideningFactor() const { return 1.0; }
  // The start: whether the hard rung starts cold (the previous solution kept for one warm retry)
  // and whether a warm start takes the multipliers with the primal point.
  virtual bool startsCold() const { return false; }
  virtual bool warmStartsMultipliers() const { return true; }
  // Response fields of the kind itself, with or without obstacles (DRCMPC: the support and the
  // requested radii).
  virtual void describe(const Eigen::VectorXd& epsilon, PlanResponse& out) const {
    (void)epsilon;
    (void)out;
  }
};

// DRCMPC with the certificate variables in the NLP (PlannerConfig::dr_formulation, and always
// with the paper's radius as given: safety_kinds.cpp says why).
bool liftedDr(PlannerKind planner, const PlannerConfig& config);

// The one place that chooses the kind for a planner (core/planner/safety_kinds.cpp).
std::unique_ptr<SafetyKind> makeSafetyKind(PlannerKind planner, const PlannerConfig& config,
                                           std::shared_ptr<const FittedCkme> model);

// Appends row to m (m's column count becomes row's size).
void appendRow(Eigen::MatrixXd& m, const Eigen::RowVectorXd& row);

}  // namespace drcmpc
