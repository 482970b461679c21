#include "python/src/model.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <limits>

#include "io/model_json.h"
#include "io/model_store.h"
#include "python/src/convert.h"
#include "python/src/errors.h"
#include "trainer/fixture_model.h"

namespace drcmpc::python {

namespace {

Model wrap(CkmeModel&& m) { return Model{std::make_shared<const CkmeModel>(std::move(m))}; }

template <typename F>
py::array_t<double> perStep(const CkmeModel& m, F value) {
  py::array_t<double> out(m.steps.size());
  auto a = out.mutable_unchecked<1>();
  for (size_t i = 0; i < m.steps.size(); ++i) a(i) = value(m.steps[i]);
  return out;
}

// Step i (1-based) of the model; FieldError "i" outside 1..N.
const CkmeStepData& stepOf(const CkmeModel& m, int i) {
  if (i < 1 || i > static_cast<int>(m.steps.size()))
    raiseFieldError("i", "must be a step in 1.." + std::to_string(m.steps.size()));
  return m.steps[static_cast<size_t>(i - 1)];
}

// A version number from Python: None (the active one) or an int >= 1.
std::optional<int> versionArgument(const std::optional<int>& v) {
  if (v && *v < 1) raiseFieldError("version", "must be >= 1, got " + std::to_string(*v));
  return v;
}

py::dict versionRecord(const ModelVersion& v) {
  py::dict d;
  d["version"] = v.version;
  d["active"] = v.active;
  d["path"] = v.path;
  d["size_bytes"] = v.size_bytes;
  d["data_path"] = v.data_path.empty() ? py::object(py::none()) : py::object(py::str(v.data_path));
  d["data_size_bytes"] = v.data_size_bytes;
  return d;
}

}  // namespace

std::shared_ptr<const CkmeModel> modelArgument(const py::handle& obj) {
  if (obj.is_none()) return nullptr;
  if (py::isinstance<Model>(obj)) return obj.cast<const Model&>().m;
  const std::string path = pathString(obj, "model");
  return std::make_shared<const CkmeModel>(loadModelFile(path));
}

void bindModel(py::module_& m) {
  py::class_<Model>(m, "Model",
                    R"(A CKME model (docs/model-format.md): one dataset per prediction step.

Read-only. Make one with Model.load(path), Model.from_dict(d), ModelStore.load(name) or
fixture_model(). Arrays are float64; N is the horizon, N_s the samples per step.)")
      .def_static(
          "load",
          [](const py::object& path) { return wrap(loadModelFile(pathString(path, "path"))); },
          py::arg("path"), "Reads and validates a model file; FieldError names the bad field.")
      .def_static(
          "from_dict", [](const py::object& d) { return wrap(modelFromJson(toJsonValue(d, ""))); },
          py::arg("model"), "The model of a dict in the model file's schema.")
      .def(
          "to_dict", [](const Model& s) { return toPython(toJson(*s.m)); },
          "The model file's content as a dict.")
      .def(
          "save",
          [](const Model& s, const py::object& path) {
            saveModelFile(*s.m, pathString(path, "path"));
          },
          py::arg("path"), "Writes the model file atomically.")
      .def_property_readonly("name", [](const Model& s) { return s.m->name; })
      .def_property_readonly(
          "version", [](const Model& s) { return s.m->version; },
          "The store's version number (0 for a model not from a store).")
      .def_property_readonly(
          "horizon", [](const Model& s) { return s.m->horizon; }, "N")
      .def_property_readonly(
          "dt", [](const Model& s) { return s.m->dt; }, "Ts [s]")
      .def_property_readonly("frame", [](const Model& s) { return toString(s.m->frame); })
      .def_property_readonly("output", [](const Model& s) { return toString(s.m->output); })
      .def_property_readonly("context", [](const Model& s) { return toString(s.m->context); })
      .def_property_readonly(
          "lambda_", [](const Model& s) { return s.m->lambda; }, "The CKME regulariser.")
      .def_property_readonly(
          "metadata",
          [](const Model& s) { return toPython(nlohmann::json::parse(s.m->metadata_json)); },
          "The model file's metadata (training configuration, errors, ...) as a dict.")
      .def_property_readonly(
          "samples",
          [](const Model& s) {
            py::array_t<long long> out(s.m->steps.size());
            auto a = out.mutable_unchecked<1>();
            for (size_t i = 0; i < s.m->steps.size(); ++i) a(i) = s.m->steps[i].Z.rows();
            return out;
          },
          "(N,) int64: N_s of each step.")
      .def_property_readonly(
          "input_length_scales",
          [](const Model& s) {
            return perStep(*s.m, [](const CkmeStepData& d) { return d.input_length_scale; });
          },
          "(N,) [m] the RBF length scale on contexts, per step.")
      .def_property_readonly(
          "output_length_scales",
          [](const Model& s) {
            return perStep(*s.m, [](const CkmeStepData& d) { return d.output_length_scale; });
          },
          "(N,) [m] the RBF length scale on outputs, per step.")
      .def_property_readonly(
          "epsilon",
          [](const Model& s) {
            return perStep(*s.m, [](const CkmeStepData& d) {
              return d.epsilon.value_or(std::numeric_limits<double>::quiet_NaN());
            });
          },
          "(N,) the calibrated MMD radius per step (NaN where the model has none).")
      .def_property_readonly(
          "steps",
          [](const Model& s) {
            py::list out;
            for (const CkmeStepData& d : s.m->steps) {
              py::dict step;
              step["i"] = d.i;
              step["Z"] = py::cast(d.Z);
              step["P"] = py::cast(d.P);
              step["input_length_scale"] = d.input_length_scale;
              step["output_length_scale"] = d.output_length_scale;
              step["epsilon"] = d.epsilon ? py::object(py::float_(*d.epsilon)) : py::none();
              out.append(step);
            }
            return out;
          },
          "Per step i = 1..N a dict: i, Z (N_s, dim z_i) contexts, P (N_s, 2) [m] outputs, "
          "input_length_scale, output_length_scale [m], epsilon (None when not calibrated); "
          "the arrays are copies.")
      .def(
          "contexts", [](const Model& s, int i) -> Eigen::MatrixXd { return stepOf(*s.m, i).Z; },
          py::arg("i"), "(N_s, dim z_i) the contexts of step i (1-based), a copy.")
      .def(
          "outputs", [](const Model& s, int i) -> Eigen::MatrixXd { return stepOf(*s.m, i).P; },
          py::arg("i"), "(N_s, 2) [m] the outputs of step i (1-based), a copy.")
      .def("__repr__", [](const Model& s) {
        return "<drcmpc.Model '" + s.m->name + "' version " + std::to_string(s.m->version) +
               ", N=" + std::to_string(s.m->horizon) + ">";
      });

  m.def(
      "fixture_model",
      [](int samples, std::uint64_t seed, int episodes) {
        if (samples < 1) raiseFieldError("samples", "must be >= 1");
        if (episodes < 1) raiseFieldError("episodes", "must be >= 1");
        FixtureOptions opt;
        opt.samples = samples;
        opt.seed = seed;
        opt.episodes = episodes;
        CkmeModel model;
        {
          py::gil_scoped_release release;
          model = makeFixtureModel(opt);
        }
        return wrap(std::move(model));
      },
      py::arg("samples") = FixtureOptions{}.samples, py::arg("seed") = FixtureOptions{}.seed,
      py::arg("episodes") = FixtureOptions{}.episodes,
      "The small seeded CKME model of `drcmpc fixture-model` (the same options give the same "
      "model, bit for bit). No solver involved: it takes milliseconds.");

  py::class_<ModelStore>(m, "ModelStore",
                         R"(The versioned model store (docs/model-format.md, "Model store").

Safe across threads and processes: readers take no lock and never see a half-written
version; publishers serialise on a file lock.)")
      .def(py::init([](const py::object& root) { return ModelStore(pathString(root, "root")); }),
           py::arg("root"), "Opens (creating if missing) the store at root.")
      .def_property_readonly("root", [](const ModelStore& s) { return s.root().string(); })
      .def("names", &ModelStore::names, "The models with at least one version, sorted.")
      .def("has", &ModelStore::has, py::arg("name"), "Whether name has at least one version.")
      .def(
          "versions",
          [](const ModelStore& s, const std::string& name) {
            py::list out;
            for (const ModelVersion& v : s.versions(name)) out.append(versionRecord(v));
            return out;
          },
          py::arg("name"),
          "Ascending: dicts with version, active, path, size_bytes, data_path, data_size_bytes.")
      .def("active_version", &ModelStore::activeVersion, py::arg("name"),
           "The active version (ACTIVE, or the highest loadable one when ACTIVE is unusable).")
      .def(
          "load",
          [](const ModelStore& s, const std::string& name, std::optional<int> version) {
            version = versionArgument(version);
            py::gil_scoped_release release;  // a file read: other threads run meanwhile
            return wrap(s.load(name, version));
          },
          py::arg("name"), py::arg("version") = py::none(),
          "The given version of name, by default the active one, validated.")
      .def(
          "publish",
          [](ModelStore& s, const std::string& name, const Model& model, bool activate) {
            py::gil_scoped_release release;  // fsyncs: other threads run meanwhile
            return s.publish(name, *model.m, "", activate);
          },
          py::arg("name"), py::arg("model"), py::arg("activate") = true,
          "Publishes model as the next version of name (atomically) and returns its number.")
      .def(
          "activate",
          [](ModelStore& s, const std::string& name, int version) {
            s.activate(name, *versionArgument(version));
          },
          py::arg("name"), py::arg("version"), "Makes an existing version the active one.")
      .def("__repr__",
           [](const ModelStore& s) { return "<drcmpc.ModelStore '" + s.root().string() + "'>"; });
}

}  // namespace drcmpc::python
