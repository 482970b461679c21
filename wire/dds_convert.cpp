#include "wire/dds_convert.h"

#include "io/json_field_error.h"
#include "io/plan_json.h"

namespace drcmpc::dds {
namespace {

msg::StateMsg stateMsg(const State& x) {
  msg::StateMsg m;
  m.px(x[kPx]);
  m.py(x[kPy]);
  m.theta(x[kTheta]);
  m.v(x[kV]);
  return m;
}

State state(const msg::StateMsg& m) { return {m.px(), m.py(), m.theta(), m.v()}; }

msg::ControlMsg controlMsg(const Control& u) {
  msg::ControlMsg m;
  m.a(u[kAccel]);
  m.delta(u[kSteer]);
  return m;
}

// A per-obstacle table (risk, epsilon_effective, dr_support_margin) as rows of
// Float64Sequence_ and back.
std::vector<drcmpc_msgs::msg::dds_::Float64Sequence_> rowsMsg(
    const std::vector<std::vector<double>>& table) {
  std::vector<drcmpc_msgs::msg::dds_::Float64Sequence_> rows(table.size());
  for (size_t i = 0; i < table.size(); ++i) rows[i].values(table[i]);
  return rows;
}

std::vector<std::vector<double>> rows(
    const std::vector<drcmpc_msgs::msg::dds_::Float64Sequence_>& m) {
  std::vector<std::vector<double>> table;
  table.reserve(m.size());
  for (const auto& row : m) table.push_back(row.values());
  return table;
}

msg::PointMsg pointMsg(const Eigen::Vector2d& p) {
  msg::PointMsg m;
  m.x(p.x());
  m.y(p.y());
  return m;
}

std::vector<msg::PointMsg> pointsMsg(const std::vector<Eigen::Vector2d>& ps) {
  std::vector<msg::PointMsg> out;
  out.reserve(ps.size());
  for (const Eigen::Vector2d& p : ps) out.push_back(pointMsg(p));
  return out;
}

std::vector<Eigen::Vector2d> points(const std::vector<msg::PointMsg>& m) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(m.size());
  for (const msg::PointMsg& p : m) out.emplace_back(p.x(), p.y());
  return out;
}

// Every obstacle's support, obstacle by obstacle and step by step, as the flat sequence of
// StepSupport_ (idl/drcmpc.idl says why it is flat).
std::vector<msg::StepSupportMsg> supportMsg(const std::vector<ObstaclePrediction>& obstacles) {
  std::vector<msg::StepSupportMsg> out;
  for (size_t o = 0; o < obstacles.size(); ++o)
    for (size_t i = 0; i < obstacles[o].support.size(); ++i) {
      const StepSupport& s = obstacles[o].support[i];
      msg::StepSupportMsg m;
      m.obstacle(static_cast<int32_t>(o));
      m.step(static_cast<int32_t>(i));
      m.samples(pointsMsg(s.samples));
      m.weights(s.weights);
      m.has_box(s.has_box);
      m.box_lo(pointMsg(s.box_lo));
      m.box_hi(pointMsg(s.box_hi));
      m.cells(pointsMsg(s.cells));
      out.push_back(std::move(m));
    }
  return out;
}

// The flat sequence back into each obstacle's support; false when an entry is out of order (each
// obstacle's steps must come in order 0, 1, ..., as supportMsg writes them).
bool readSupport(const std::vector<msg::StepSupportMsg>& m,
                 std::vector<ObstaclePrediction>& obstacles) {
  for (const msg::StepSupportMsg& s : m) {
    if (s.obstacle() < 0 || static_cast<size_t>(s.obstacle()) >= obstacles.size()) return false;
    std::vector<StepSupport>& steps = obstacles[static_cast<size_t>(s.obstacle())].support;
    if (s.step() != static_cast<int32_t>(steps.size())) return false;
    StepSupport out;
    out.samples = points(s.samples());
    out.weights = s.weights();
    out.has_box = s.has_box();
    out.box_lo = Eigen::Vector2d(s.box_lo().x(), s.box_lo().y());
    out.box_hi = Eigen::Vector2d(s.box_hi().x(), s.box_hi().y());
    out.cells = points(s.cells());
    steps.push_back(std::move(out));
  }
  return true;
}

std::optional<PlanStatus> planStatus(const std::string& s) {
  for (PlanStatus p :
       {PlanStatus::Solved, PlanStatus::SolvedSoft, PlanStatus::Fallback, PlanStatus::Invalid})
    if (s == toString(p)) return p;
  return std::nullopt;
}

}  // namespace

msg::PlanRequestMsg toMsg(const PlanRequest& r, const std::string& client_id,
                          const std::string& model) {
  msg::PlanRequestMsg m;
  m.client_id(client_id);
  m.request_id(r.request_id);
  m.planner(r.planner);
  m.model(model);
  m.ego(stateMsg(r.ego));
  m.u_prev(controlMsg(r.u_prev));
  for (const ObstacleObservation& o : r.obstacles) {
    msg::ObstacleMsg om;
    om.id(o.id);
    om.state(stateMsg(o.state));
    om.obstacle_class(o.obstacle_class);
    m.obstacles().push_back(om);
  }
  m.has_v_ref(r.v_ref.has_value());
  m.v_ref(r.v_ref.value_or(0.0));
  m.has_epsilon(r.epsilon.has_value());
  m.epsilon(r.epsilon.value_or(0.0));
  m.epsilon_from_model(r.epsilon_from_model);
  m.has_alpha(r.alpha.has_value());
  m.alpha(r.alpha.value_or(0.0));
  m.has_d_safe(r.d_safe.has_value());
  m.d_safe(r.d_safe.value_or(0.0));
  m.report_support(r.report_support);
  return m;
}

WireRequest fromMsg(const msg::PlanRequestMsg& m) {
  WireRequest w;
  w.client_id = m.client_id();
  w.model = m.model();
  PlanRequest& r = w.request;
  r.request_id = m.request_id();
  r.planner = m.planner();
  r.ego = state(m.ego());
  r.u_prev = Control(m.u_prev().a(), m.u_prev().delta());
  for (const msg::ObstacleMsg& o : m.obstacles())
    r.obstacles.push_back({o.id(), state(o.state()), o.obstacle_class()});
  if (m.has_v_ref()) r.v_ref = m.v_ref();
  if (m.has_epsilon()) r.epsilon = m.epsilon();
  r.epsilon_from_model = m.epsilon_from_model();
  if (m.has_alpha()) r.alpha = m.alpha();
  if (m.has_d_safe()) r.d_safe = m.d_safe();
  r.report_support = m.report_support();
  return w;
}

msg::PlanResponseMsg toMsg(const PlanResponse& r, const std::string& client_id) {
  msg::PlanResponseMsg m;
  m.client_id(client_id);
  m.request_id(r.request_id);
  m.status(toString(r.status));
  m.message(r.message);
  m.field(r.field);
  m.planner(r.planner);
  m.model_name(r.model_name);
  m.model_version(r.model_version);
  for (const Control& u : r.controls) m.controls().push_back(controlMsg(u));
  for (const State& x : r.states) m.states().push_back(stateMsg(x));
  for (const ObstaclePrediction& o : r.obstacles) {
    msg::ObstaclePredictionMsg om;
    om.id(o.id);
    om.predictor(o.predictor);
    om.predicted(pointsMsg(o.predicted));
    m.obstacles().push_back(om);
  }
  m.risk(rowsMsg(r.risk));
  m.epsilon(r.epsilon);
  m.epsilon_effective(rowsMsg(r.epsilon_effective));
  m.iterations(r.iterations);
  m.solve_ms(r.solve_ms);
  m.cost(r.cost);
  m.max_slack(r.max_slack);
  m.solver_status(r.solver_status);
  m.warm_started(r.warm_started);
  for (const PlanAttempt& a : r.attempts) {
    msg::PlanAttemptMsg am;
    am.kind(a.kind);
    am.status(a.status);
    am.iterations(a.iterations);
    am.ms(a.ms);
    am.evaluation_errors(a.evaluation_errors);
    m.attempts().push_back(am);
  }
  m.dr_support(r.dr_support);
  m.dr_support_margin(rowsMsg(r.dr_support_margin));
  m.fallback_cause(toString(r.fallback_cause));
  m.support(supportMsg(r.obstacles));
  m.saturation_radius(rowsMsg(r.saturation_radius));
  m.distance_to_distributions(rowsMsg(r.distance_to_distributions));
  m.dr_centre(r.dr_centre);
  m.dr_kernel_length(r.dr_kernel_length);
  return m;
}

msg::PlanResponseMsg statusMsg(const std::string& client_id, const std::string& request_id,
                               const std::string& status, const std::string& message,
                               const std::string& field) {
  msg::PlanResponseMsg m;
  m.client_id(client_id);
  m.request_id(request_id);
  m.status(status);
  m.message(message);
  m.field(field);
  return m;
}

std::optional<PlanResponse> responseFromMsg(const msg::PlanResponseMsg& m) {
  const auto status = planStatus(m.status());
  if (!status) return std::nullopt;
  PlanResponse r;
  r.request_id = m.request_id();
  r.status = *status;
  r.message = m.message();
  r.field = m.field();
  r.planner = m.planner();
  r.model_name = m.model_name();
  r.model_version = m.model_version();
  for (const auto& u : m.controls()) r.controls.emplace_back(u.a(), u.delta());
  for (const auto& x : m.states()) r.states.push_back(state(x));
  for (const auto& o : m.obstacles()) {
    ObstaclePrediction p;
    p.id = o.id();
    p.predictor = o.predictor();
    p.predicted = points(o.predicted());
    r.obstacles.push_back(std::move(p));
  }
  if (!readSupport(m.support(), r.obstacles)) return std::nullopt;  // as a malformed message
  r.risk = rows(m.risk());
  r.epsilon = m.epsilon();
  r.epsilon_effective = rows(m.epsilon_effective());
  r.iterations = m.iterations();
  r.solve_ms = m.solve_ms();
  r.cost = m.cost();
  r.max_slack = m.max_slack();
  r.solver_status = m.solver_status();
  r.warm_started = m.warm_started();
  for (const auto& a : m.attempts())
    r.attempts.push_back({a.kind(), a.status(), a.iterations(), a.ms(), a.evaluation_errors()});
  r.dr_support = m.dr_support();
  r.dr_support_margin = rows(m.dr_support_margin());
  r.saturation_radius = rows(m.saturation_radius());
  r.distance_to_distributions = rows(m.distance_to_distributions());
  r.dr_centre = m.dr_centre();
  r.dr_kernel_length = m.dr_kernel_length();
  try {
    r.fallback_cause = fallbackCauseFromName(m.fallback_cause());
  } catch (const std::invalid_argument&) {
    return std::nullopt;  // a cause this build does not know: as an unknown status
  }
  return r;
}

}  // namespace drcmpc::dds
