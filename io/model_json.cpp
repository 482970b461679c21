#include "io/model_json.h"
#include "io/json_read.h"

#include <fstream>
#include <sstream>

namespace drcmpc {
namespace {

using nlohmann::json;

Eigen::MatrixXd matrix(const json& j, const std::string& field) {
  if (!j.is_array() || j.empty()) throw FieldError(field, "must be a non-empty array of rows");
  const size_t cols = j[0].is_array() ? j[0].size() : 0;
  Eigen::MatrixXd M(j.size(), cols);
  for (size_t r = 0; r < j.size(); ++r) {
    if (!j[r].is_array() || j[r].size() != cols)
      throw FieldError(field, "row " + std::to_string(r) + " must be an array of " +
                                  std::to_string(cols) + " numbers");
    for (size_t c = 0; c < cols; ++c) {
      if (!j[r][c].is_number())
        throw FieldError(field, "row " + std::to_string(r) + " column " + std::to_string(c) +
                                    " must be a number");
      M(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = j[r][c].get<double>();
    }
  }
  return M;
}

json rows(const Eigen::MatrixXd& M) {
  json a = json::array();
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < M.cols(); ++c) row.push_back(M(r, c));
    a.push_back(row);
  }
  return a;
}

template <class T>
T get(const json& j, const std::string& key, const std::string& field) {
  auto it = j.find(key);
  if (it == j.end()) throw FieldError(field, "is missing");
  try {
    return it->get<T>();
  } catch (const json::exception&) {
    throw FieldError(field, "has the wrong type");
  }
}

}  // namespace

CkmeModel modelFromJson(const json& j) {
  if (!j.is_object()) throw FieldError("model", "must be a JSON object");
  const std::string format = get<std::string>(j, "format", "format");
  if (format != kModelFormat)
    throw FieldError("format", "is '" + format + "', expected '" + kModelFormat + "'");
  CkmeModel m;
  m.name = get<std::string>(j, "name", "name");
  m.version = get<int>(j, "version", "version");
  m.horizon = get<int>(j, "horizon", "horizon");
  m.dt = get<double>(j, "dt", "dt");
  m.lambda = get<double>(j, "lambda", "lambda");
  const std::string frame = get<std::string>(j, "frame", "frame");
  if (frame == "ego_relative_x")
    m.frame = CkmeFrame::EgoRelativeX;
  else if (frame == "absolute")
    m.frame = CkmeFrame::Absolute;
  else
    throw FieldError("frame", "must be 'ego_relative_x' or 'absolute'");
  const std::string output = get<std::string>(j, "output", "output");
  if (output == "residual_cv")
    m.output = CkmeOutput::ResidualCv;
  else if (output == "position")
    m.output = CkmeOutput::Position;
  else
    throw FieldError("output", "must be 'residual_cv' or 'position'");
  const std::string context = get<std::string>(j, "context", "context");
  if (context == "paper")
    m.context = CkmeContext::Paper;
  else if (context == "paper+obstacle_velocity")
    m.context = CkmeContext::PaperObstacleVelocity;
  else
    throw FieldError("context", "must be 'paper' or 'paper+obstacle_velocity'");
  const json& steps = j.contains("steps") ? j["steps"] : json();
  if (!steps.is_array()) throw FieldError("steps", "must be an array");
  for (size_t s = 0; s < steps.size(); ++s) {
    const std::string f = "steps[" + std::to_string(s) + "]";
    const json& st = steps[s];
    if (!st.is_object()) throw FieldError(f, "must be an object");
    CkmeStepData d;
    d.i = get<int>(st, "i", f + ".i");
    if (!st.contains("Z")) throw FieldError(f + ".Z", "is missing");
    if (!st.contains("P")) throw FieldError(f + ".P", "is missing");
    d.Z = matrix(st["Z"], f + ".Z");
    d.P = matrix(st["P"], f + ".P");
    d.input_length_scale = get<double>(st, "input_length_scale", f + ".input_length_scale");
    d.output_length_scale = get<double>(st, "output_length_scale", f + ".output_length_scale");
    if (auto e = st.find("epsilon"); e != st.end() && !e->is_null()) {
      if (!e->is_number()) throw FieldError(f + ".epsilon", "must be a number");
      d.epsilon = e->get<double>();
    }
    m.steps.push_back(std::move(d));
  }
  if (auto md = j.find("metadata"); md != j.end()) m.metadata_json = md->dump();
  try {
    m.validate();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const auto colon = what.find(':');
    throw FieldError(what.substr(0, colon),
                     colon == std::string::npos ? what : what.substr(colon + 2));
  }
  return m;
}

json toJson(const CkmeModel& m) {
  json steps = json::array();
  for (const CkmeStepData& d : m.steps) {
    json st = {{"i", d.i},
               {"Z", rows(d.Z)},
               {"P", rows(d.P)},
               {"input_length_scale", d.input_length_scale},
               {"output_length_scale", d.output_length_scale}};
    st["epsilon"] = d.epsilon ? json(*d.epsilon) : json(nullptr);
    steps.push_back(st);
  }
  return {{"format", kModelFormat},
          {"name", m.name},
          {"version", m.version},
          {"horizon", m.horizon},
          {"dt", m.dt},
          {"frame", toString(m.frame)},
          {"output", toString(m.output)},
          {"context", toString(m.context)},
          {"lambda", m.lambda},
          {"steps", steps},
          {"metadata", json::parse(m.metadata_json.empty() ? "{}" : m.metadata_json)}};
}

CkmeModel loadModelFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FieldError("model", "cannot open '" + path + "'");
  json j;
  try {
    std::stringstream text;
    text << in.rdbuf();
    j = json_read::parseStrict(text.str());
  } catch (const json::parse_error& e) {
    throw FieldError("model", "'" + path + "' is not valid JSON: " + e.what());
  }
  return modelFromJson(j);
}

void saveModelFile(const CkmeModel& m, const std::string& path) {
  writeFileAtomically(path, toJson(m).dump(1) + "\n");
}

}  // namespace drcmpc
