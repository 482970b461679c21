#include "bench/independent_instances.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "core/predict/context.h"

namespace drcmpc {
namespace {

// Draws from std::mt19937_64, whose sequence the standard fixes, through this file's own
// transforms (the standard library's distributions differ between implementations).
class Draw {
 public:
  Draw(std::uint64_t seed, int id)
      : gen_(seed * 0x9E3779B97F4A7C15ULL + static_cast<unsigned>(id)) {}
  double uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double logUniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  double normal(double sd) {
    // Box-Muller; 1 - u keeps the logarithm's argument in (0, 1].
    const double u = 1.0 - uniform(), v = uniform();
    return sd * std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * M_PI * v);
  }
  int pick(std::initializer_list<int> values) {
    const auto k = static_cast<size_t>(uniform() * static_cast<double>(values.size()));
    return *(values.begin() + std::min(k, values.size() - 1));
  }
  // A length-scale factor: 1 (the median heuristic itself) half the time, else in [0.3, 3].
  double scaleFactor() { return uniform() < 0.5 ? 1.0 : logUniform(0.3, 3.0); }

 private:
  std::mt19937_64 gen_;
};

// sqrt(0.5 * median of the squared pairwise distances between rows): the median heuristic, with
// the lower median; 1 when all rows coincide.
double medianLengthScale(const Eigen::MatrixXd& X) {
  std::vector<double> d2;
  for (Eigen::Index a = 0; a < X.rows(); ++a)
    for (Eigen::Index b = a + 1; b < X.rows(); ++b)
      d2.push_back((X.row(a) - X.row(b)).squaredNorm());
  if (d2.empty()) return 1.0;
  const auto mid = d2.begin() + static_cast<std::ptrdiff_t>((d2.size() - 1) / 2);
  std::nth_element(d2.begin(), mid, d2.end());
  return *mid > 0.0 ? std::sqrt(0.5 * *mid) : 1.0;
}

// One synthetic interaction: the ego's plan and the obstacle's observed start and true path.
struct Sample {
  Eigen::Matrix2Xd ego;       // p(0..N-1), world frame
  State observed;             // the obstacle as observed at time 0
  Eigen::Matrix2Xd obstacle;  // its true positions p_obs(1..N), with sample noise
};

struct Nominal {
  double ego_y, start_spread;  // [m]
  double dx0, y0, speed;       // the obstacle's offset ahead [m], lateral position [m], [m/s]
};

Sample drawSample(Draw& d, const Nominal& n, int horizon, double dt) {
  Sample s;
  const double v = d.uniform(8.0, 12.0);
  const Eigen::Vector2d p0(d.normal(n.start_spread), n.ego_y + d.normal(n.start_spread));
  s.ego.resize(2, horizon);
  s.ego.col(0) = p0;
  for (int k = 1; k < horizon; ++k)
    s.ego.col(k) = p0 + Eigen::Vector2d(k * dt * v + d.normal(0.05), d.normal(0.05));
  const Eigen::Vector2d start(p0.x() + n.dx0, n.y0);
  s.observed = State(start.x() + d.normal(0.1), start.y() + d.normal(0.1), 0.0, n.speed);
  const double speed = n.speed + d.normal(0.2), heading = d.normal(0.05);
  s.obstacle.resize(2, horizon);
  for (int i = 1; i <= horizon; ++i)
    s.obstacle.col(i - 1) = start +
                            i * dt * speed * Eigen::Vector2d(std::cos(heading), std::sin(heading)) +
                            Eigen::Vector2d(d.normal(0.03), d.normal(0.03));
  return s;
}

CkmeModel fitModel(Draw& d, const Nominal& n, int samples, double input_factor,
                   double output_factor, double epsilon, int id) {
  CkmeModel m;
  m.name = "independent-" + std::to_string(id);
  m.version = 1;
  m.horizon = 8;
  m.dt = 0.1;
  m.frame = CkmeFrame::EgoRelativeX;
  m.output = CkmeOutput::ResidualCv;
  m.context = CkmeContext::Paper;
  m.lambda = 1e-4;
  std::vector<Sample> data;
  for (int j = 0; j < samples; ++j) data.push_back(drawSample(d, n, m.horizon, m.dt));
  const ContextSpec spec = ContextSpec::of(m);
  for (int i = 1; i <= m.horizon; ++i) {
    CkmeStepData st;
    st.i = i;
    st.Z.resize(samples, spec.contextDim(i));
    st.P.resize(samples, 2);
    for (int j = 0; j < samples; ++j) {
      const Sample& s = data[static_cast<size_t>(j)];
      Eigen::VectorXd z(spec.contextDim(i));
      buildContext(spec, i, s.ego, s.observed, z);
      st.Z.row(j) = z.transpose();
      st.P.row(j) = outputRow(spec, i, s.ego(0, 0), s.observed, s.obstacle.col(i - 1)).transpose();
    }
    st.input_length_scale = input_factor * medianLengthScale(st.Z);
    st.output_length_scale = output_factor * medianLengthScale(st.P);
    st.epsilon = epsilon;
    m.steps.push_back(std::move(st));
  }
  char meta[256];
  std::snprintf(meta, sizeof meta,
                "{\"generator\":\"independent_instances\",\"id\":%d,\"input_scale_factor\":%.17g,"
                "\"output_scale_factor\":%.17g}",
                id, input_factor, output_factor);
  m.metadata_json = meta;
  m.validate();
  return m;
}

}  // namespace

std::string IndependentInstance::describe() const {
  char line[256];
  std::snprintf(line, sizeof line,
                "N_s %d, %d obstacle%s, length scales x%.2f (inputs) x%.2f (outputs), eps %.3f, "
                "ego px %.2f v %.1f",
                samples, obstacles, obstacles == 1 ? "" : "s", input_scale_factor,
                output_scale_factor, epsilon, request.ego[kPx], request.ego[kV]);
  return line;
}

IndependentInstance makeIndependentInstance(std::uint64_t seed, int id) {
  Draw d(seed, id);
  IndependentInstance inst;
  inst.id = id;
  inst.samples = d.pick({8, 16, 32, 64});
  inst.obstacles = d.pick({1, 2, 3, 4});
  inst.input_scale_factor = d.scaleFactor();
  inst.output_scale_factor = d.scaleFactor();
  inst.epsilon = d.logUniform(0.01, 1.0);
  Nominal n;
  n.ego_y = d.uniform(0.3, 1.0);
  n.start_spread = d.uniform(0.05, 0.15);
  n.dx0 = d.uniform(6.0, 14.0);
  n.y0 = d.uniform(0.0, 1.8);
  n.speed = d.uniform(0.0, 3.0);
  inst.model = fitModel(d, n, inst.samples, inst.input_scale_factor, inst.output_scale_factor,
                        inst.epsilon, id);
  PlanRequest& r = inst.request;
  r.request_id = "independent-" + std::to_string(id);
  r.planner = "drcmpc";
  const double px0 = d.uniform(0.0, 3.0);
  r.ego = State(px0, n.ego_y, 0.0, d.uniform(8.0, 12.0));
  r.obstacles.push_back({"o0", State(px0 + n.dx0, n.y0, 0.0, n.speed)});
  for (int o = 1; o < inst.obstacles; ++o)
    r.obstacles.push_back(
        {"o" + std::to_string(o),
         State(px0 + n.dx0 + 10.0 * o, d.uniform(0.0, 1.8), 0.0, d.uniform(0.0, 3.0))});
  r.epsilon = inst.epsilon;
  r.alpha = 0.1;
  r.d_safe = 0.5;
  return inst;
}

std::vector<IndependentInstance> makeIndependentInstances(std::uint64_t seed, int count) {
  std::vector<IndependentInstance> out;
  out.reserve(static_cast<size_t>(count));
  for (int id = 0; id < count; ++id) out.push_back(makeIndependentInstance(seed, id));
  return out;
}

}  // namespace drcmpc
