// _lockworm: the compiled half of the lockworm Python package
// (python/README.md). It binds what the lockworm program runs, not a copy of
// it: the scene reader and checks (scene/), run::run_scene with the same
// options and report the program writes, and for stepping, the rig
// (run::make_neural_rig) around a body the Simulation owns. Scenes cross as
// JSON text, so a dict reaches the scene reader exactly as a file does.
// Long calls release the GIL; Ctrl-C stops them between two steps.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <array>
#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "analysis/gait.hpp"
#include "anatomy/muscles.hpp"
#include "physics/integrator.hpp"
#include "physics/model.hpp"
#include "report/report.hpp"
#include "run/rig.hpp"
#include "run/run.hpp"
#include "scene/scene.hpp"
#include "scene/scene_model.hpp"
#include "stimuli/stimulus.hpp"

namespace py = pybind11;
namespace fs = std::filesystem;
using namespace lockworm;

namespace {

// A scene as the Python side hands it over: a file (read as the program
// reads it, settings applied the same way) or a JSON document with the name
// its messages use (and whose folder its relative paths start from).
scene::Scene read_scene(const std::optional<fs::path>& file, const std::string& text, const std::string& source,
                        const std::vector<std::string>& settings) {
  if (file) return scene::load_scene(*file, settings);
  nlohmann::json document;
  try {
    document = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw scene::SceneError(source + ": not valid JSON: " + e.what());
  }
  if (document.is_object())
    for (const std::string& s : settings) scene::apply_setting(document, s);
  return scene::parse_scene(document, source);
}

// Asked between steps with the GIL released: whether Python has a pending
// signal (Ctrl-C). Its handler runs here and leaves KeyboardInterrupt set,
// raised once the call returns to Python. At most every 50 ms of wall time:
// taking the GIL at every step would make the steps wait on any other busy
// Python thread (up to its 5 ms switch interval each).
bool python_interrupted() {
  thread_local auto last = std::chrono::steady_clock::time_point{};
  const auto now = std::chrono::steady_clock::now();
  if (now - last < std::chrono::milliseconds(50)) return false;
  last = now;
  py::gil_scoped_acquire gil;
  return PyErr_CheckSignals() != 0;
}

std::string document_text(const fs::path& file) { return scene::read_scene_document(file).dump(); }

std::string check_text(const std::optional<fs::path>& file, const std::string& text, const std::string& source,
                  const std::vector<std::string>& settings) {
  return scene::check_scene(read_scene(file, text, source, settings));
}

// One run, as `lockworm run` makes it: the same options, warnings on
// standard error, the browser report written into the staging folder.
void run_to(const std::optional<fs::path>& file, const std::string& text, const std::string& source,
         const fs::path& out, const std::string& backend, const std::vector<std::string>& settings, bool report) {
  const scene::Scene scene = read_scene(file, text, source, settings);
  run::RunOptions options;
  options.backend = backend;
  options.on_warning = [](const std::string& w) { std::cerr << "lockworm: warning: " << w << '\n'; };
  if (report)
    options.before_commit = [](const fs::path& staging) { report::write_report(staging, staging / "report.html"); };
  options.stop_requested = python_interrupted;
  try {
    py::gil_scoped_release released;
    run::run_scene(scene, out, options);
  } catch (const run::RunInterrupted&) {
    throw py::error_already_set();  // the KeyboardInterrupt
  }
}

// A neural scene stepped from Python: the rig the run builds, around a body
// this object owns, with nothing written to disk. Stimuli added here join
// the scene's own list, which the closed loop reads at every step.
class Simulation {
 public:
  Simulation(scene::Scene scene, const std::string& backend)
      : scene_(std::move(scene)),
        model_(physics::Model::worm(scene_.physics)),
        state_(model_.initial_state(scene_.pose)),
        stepper_(model_) {
    run::RigOptions options;
    options.backend = backend;
    // touch() may add any touch later: its channels exist from the start
    // (a channel nothing touches adds no drive).
    for (const neural::Sense s : {neural::Sense::gentle_touch_anterior, neural::Sense::gentle_touch_posterior,
                                  neural::Sense::harsh_touch_anterior, neural::Sense::harsh_touch_posterior})
      options.senses[static_cast<std::size_t>(s)] = true;
    rig_ = run::make_neural_rig(scene_, model_, state_, stepper_, options);
    channels_ = scene::driven_senses(scene_);
    for (std::size_t s = 0; s < channels_.size(); ++s) channels_[s] = channels_[s] || options.senses[s];
    for (const neural::Neuron& n : rig_->circuit.network.neurons) {
      index_[n.name] = static_cast<int>(names_.size());
      names_.push_back(n.name);
    }
  }

  // n neural steps (each with its physics steps); stops early, between two
  // steps, on Ctrl-C.
  void step(std::int64_t n) {
    if (n < 0) throw py::value_error("step: n must be >= 0, not " + std::to_string(n));
    bool interrupted = false;
    {
      py::gil_scoped_release released;
      for (std::int64_t i = 0; i < n; ++i) {
        for (const auto& [neuron, mV] : injected_) rig_->loop->add_impulse(neuron, mV);
        rig_->loop->advance();
        if (python_interrupted()) {
          interrupted = true;
          break;
        }
      }
    }
    if (interrupted) throw py::error_already_set();
  }

  double time() const { return state_.time; }
  std::int64_t neural_steps() const { return rig_->loop->neural_steps(); }
  double neural_dt() const { return scene_.neural.neural_dt; }
  const std::vector<std::string>& neuron_names() const { return names_; }
  std::string backend() const { return rig_->backend->name(); }

  py::array_t<double> body_positions() const {
    const auto nodes = static_cast<py::ssize_t>(model_.node_count());
    py::array_t<double> a({nodes, py::ssize_t{3}});
    std::copy(state_.x.data(), state_.x.data() + 3 * nodes, a.mutable_data());
    return a;
  }

  py::array_t<double> midline() const {
    const analysis::MidlineFrame f = analysis::midline(model_, state_);
    py::array_t<double> a({static_cast<py::ssize_t>(f.points.size()), py::ssize_t{2}});
    auto m = a.mutable_unchecked<2>();
    for (std::size_t p = 0; p < f.points.size(); ++p) {
      m(static_cast<py::ssize_t>(p), 0) = f.points[p].x();
      m(static_cast<py::ssize_t>(p), 1) = f.points[p].y();
    }
    return a;
  }

  py::array_t<double> neuron_voltages() const {
    py::array_t<double> a(static_cast<py::ssize_t>(rig_->backend->neuron_count()));
    for (int i = 0; i < rig_->backend->neuron_count(); ++i) a.mutable_data()[i] = rig_->backend->potential_mV(i);
    return a;
  }

  py::array_t<double> muscle_activations() const {
    py::array_t<double> a(static_cast<py::ssize_t>(anatomy::kMuscleCount));
    for (int m = 0; m < anatomy::kMuscleCount; ++m) a.mutable_data()[m] = rig_->backend->theta(m);
    return a;
  }

  // One stimuli[] element of a scene (JSON text), read by the same
  // registry as the scene's own, joining them from now on: its time_s, if
  // it has one, is simulated time. Each sense it drives must have its
  // channel (the touches always do; another kind needs one of its kind in
  // the scene), or it would act on nothing.
  void add_stimulus(const std::string& text, const std::string& name) {
    nlohmann::json element, resolved;
    try {
      element = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      throw scene::SceneError(name + ": not valid JSON: " + e.what());
    }
    scene::Reader reader(element, "", name, resolved);
    std::shared_ptr<const stimuli::Stimulus> stimulus = stimuli::read_stimulus(reader);
    reader.finish();
    for (const neural::Sense sense : stimulus->senses())
      if (!channels_[static_cast<std::size_t>(sense)])
        throw scene::SceneError(name + ": a " + stimulus->type() + " drives " + neural::to_string(sense) +
                                ", which has no sensory channel here: put a " + stimulus->type() +
                                " in the scene's stimuli[] (it may start late) so the circuit gets one");
    scene_.stimuli.push_back(std::move(stimulus));
  }

  // Extra drive (mV, as the encoder's drive: I/gL) added to one neuron at
  // every following step until set back to 0: a current clamp.
  void inject(const std::string& neuron, double mV) {
    const auto i = index_.find(neuron);
    if (i == index_.end())
      throw py::value_error("inject: '" + neuron + "' is not a neuron of circuit " + rig_->circuit.name);
    std::erase_if(injected_, [&](const auto& e) { return e.first == i->second; });
    if (mV != 0.0) injected_.emplace_back(i->second, mV);
  }

 private:
  scene::Scene scene_;  // its stimuli are what the loop reads
  physics::Model model_;
  physics::State state_;
  physics::Stepper stepper_;
  std::unique_ptr<run::NeuralRig> rig_;
  std::vector<std::string> names_;
  std::map<std::string, int> index_;
  std::vector<std::pair<int, double>> injected_;
  std::array<bool, neural::kSenseCount> channels_{};  // senses with a sensory channel
};

}  // namespace

PYBIND11_MODULE(_lockworm, m) {
  m.doc() = "The compiled core of the lockworm package (use `import lockworm`).";
  // Bad scenes are bad arguments: ValueError, with the file and key named.
  py::register_exception<scene::SceneError>(m, "SceneError", PyExc_ValueError);

  m.def("document_text", &document_text, py::arg("file"));
  m.def("check", &check_text, py::arg("file"), py::arg("text"), py::arg("source"), py::arg("settings"));
  m.def("run", &run_to, py::arg("file"), py::arg("text"), py::arg("source"), py::arg("out"), py::arg("backend"),
        py::arg("settings"), py::arg("report"));
  m.def("scene_settings", &scene::scene_settings, py::arg("settings"), py::arg("network_file"), py::arg("duration_s"));

  py::class_<Simulation>(m, "Simulation")
      .def(py::init([](const std::optional<fs::path>& file, const std::string& text, const std::string& source,
                       const std::vector<std::string>& settings, const std::string& backend) {
             return std::make_unique<Simulation>(read_scene(file, text, source, settings), backend);
           }),
           py::arg("file"), py::arg("text"), py::arg("source"), py::arg("settings"), py::arg("backend"))
      .def("step", &Simulation::step, py::arg("n") = 1)
      .def_property_readonly("time", &Simulation::time)
      .def_property_readonly("neural_steps", &Simulation::neural_steps)
      .def_property_readonly("neural_dt", &Simulation::neural_dt)
      .def_property_readonly("neuron_names", &Simulation::neuron_names)
      .def_property_readonly("backend", &Simulation::backend)
      .def("body_positions", &Simulation::body_positions)
      .def("midline", &Simulation::midline)
      .def("neuron_voltages", &Simulation::neuron_voltages)
      .def("muscle_activations", &Simulation::muscle_activations)
      .def("add_stimulus", &Simulation::add_stimulus, py::arg("text"), py::arg("name"))
      .def("inject", &Simulation::inject, py::arg("neuron"), py::arg("mV"));
  m.attr("muscle_names") = anatomy::muscle_names();
}
