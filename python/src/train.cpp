// drcmpc.train: `drcmpc train` from Python (trainer/model_update.h), with a progress callback.
#include <pybind11/stl.h>

#include <mutex>
#include <optional>

#include "io/model_store.h"
#include "python/src/convert.h"
#include "python/src/errors.h"
#include "python/src/model.h"
#include "python/src/solve_lock.h"
#include "python/src/train.h"
#include "trainer/model_update.h"

namespace drcmpc::python {

namespace {

// Thrown through the trainer when the progress callback raised: it unwinds the job.
struct CallbackRaised {};

py::dict train(const py::object& config_path, const py::object& store, const py::object& name,
               const py::object& progress, const std::optional<int>& threads) {
  TrainConfig config = loadTrainConfigFile(pathString(config_path, "config_path"));
  if (!name.is_none()) config.name = name.cast<std::string>();
  if (threads) {
    if (*threads < 1) raiseFieldError("threads", "must be >= 1");
    config.threads = *threads;
    config.fit.threads = *threads;
  }
  ModelStore::validateName(config.name);
  ModelStore s = py::isinstance<ModelStore>(store) ? store.cast<ModelStore>()
                                                   : ModelStore(pathString(store, "store"));
  if (!progress.is_none() && !PyCallable_Check(progress.ptr()))
    throw py::type_error("progress must be callable(fraction: float, stage: str)");

  // The callback runs with the GIL taken back, on this thread or the trainer's fitting threads;
  // an exception it raises is kept, and CallbackRaised unwinds the job (the fit rethrows a
  // callback's exception on this thread, trainer/ckme_fit.cpp) before anything is published.
  std::mutex error_mutex;
  std::optional<py::error_already_set> error;
  TrainingProgress on_progress;
  if (!progress.is_none())
    on_progress = [&](double fraction, const std::string& stage) {
      py::gil_scoped_acquire gil;
      InCallback marked;
      try {
        progress(fraction, stage);
      } catch (py::error_already_set& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::move(e);
        throw CallbackRaised{};
      }
    };
  PublishedModel published;
  try {
    SolveSection section;
    published = trainAndPublish(s, config.name, config, on_progress);
  } catch (const CallbackRaised&) {
  }
  if (error) {
    error->restore();
    throw py::error_already_set();
  }
  const TrainingOutcome& o = published.outcome;
  py::list report;
  for (const StepFitReport& r : o.report) {
    py::dict d;
    d["i"] = r.i;
    d["pairs"] = r.pairs;
    d["test_pairs"] = r.test_pairs;
    d["input_length_scale"] = r.input_length_scale;
    d["output_length_scale"] = r.output_length_scale;
    d["mse_selected_m2"] = r.mse_selected;
    d["mse_random_median_m2"] = r.mse_random_median;
    d["mse_constant_velocity_m2"] = r.mse_constant_velocity;
    d["epsilon"] = r.epsilon ? py::object(py::float_(*r.epsilon)) : py::object(py::none());
    report.append(d);
  }
  py::dict out;
  out["name"] = config.name;
  out["version"] = published.version;
  out["model"] = Model{std::make_shared<const CkmeModel>(o.model)};
  out["episodes"] = o.data.size();
  out["generated_episodes"] = o.generated_episodes;
  out["generate_seconds"] = o.generate_seconds;
  out["fit_seconds"] = o.fit_seconds;
  out["report"] = report;
  return out;
}

}  // namespace

void bindTrain(py::module_& m) {
  m.def("train", &train, py::arg("config_path"), py::arg("store"), py::arg("name") = py::none(),
        py::arg("progress") = py::none(), py::arg("threads") = py::none(),
        R"(Trains a model as `drcmpc train` does (docs/training.md) and publishes it.

Generates interaction data from the configuration (config/train/), fits the CKME and
publishes it as a new, active version of name (default: the configuration's) in store (a
ModelStore or a directory). progress(fraction, stage) is called as the job goes (fraction in
[0, 1]; stage 'generating data', 'fitting', 'published'); an exception it raises aborts the
job before anything is published. threads: worker processes for the data (default: the
cores). Returns a dict: name, version, model (a Model), episodes, generated_episodes,
generate_seconds, fit_seconds, report (per step: held-out errors, length scales, epsilon).
Episodes run in forked worker processes: call it from the main thread of a process that
has not started other threads doing work.)");
}

}  // namespace drcmpc::python
