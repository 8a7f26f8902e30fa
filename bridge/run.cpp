#include "bridge/run.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <system_error>

#include "bridge/backends.hpp"
#include "bridge/closed_loop.hpp"
#include "bridge/scene_model.hpp"
#include "bridge/wcon.hpp"
#include "physics/integrator.hpp"
#include "physics/model.hpp"
#include "physics/sine_driver.hpp"

namespace lockworm::bridge {

namespace fs = std::filesystem;

namespace {

// Removes the temporary folder unless the run got to the end.
class StagingDir {
 public:
  explicit StagingDir(const fs::path& target) : target_(target) {
    const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
    fs::create_directories(parent);
    path_ = parent / (target.filename().string() + ".partial");
    fs::remove_all(path_);
    fs::create_directory(path_);
  }
  ~StagingDir() {
    std::error_code ignored;
    if (!committed_) fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }
  void commit() {
    if (fs::exists(target_)) fs::remove_all(target_);
    fs::rename(path_, target_);
    committed_ = true;
  }

 private:
  fs::path target_;
  fs::path path_;
  bool committed_ = false;
};

void check_output_dir(const fs::path& dir) {
  if (!fs::exists(dir)) return;
  if (!fs::is_directory(dir)) throw SceneError(dir.string() + ": --out exists and is not a folder");
  if (fs::is_empty(dir) || fs::exists(dir / "summary.json")) return;
  throw SceneError(dir.string() + ": --out is a non-empty folder that is not a lockworm output; refusing to replace it");
}

physics::MidlineFrame midline(const physics::Model& model, const physics::State& s) {
  physics::MidlineFrame f;
  f.time = s.time;
  for (const physics::Vec3& c : physics::ring_centres(model, s.x)) f.points.emplace_back(c.x(), c.y());
  return f;
}

void write_trajectory_header(std::ostream& out, int nodes) {
  out << "time_s";
  for (int i = 0; i < nodes; ++i) out << ",n" << i << "_x_m,n" << i << "_y_m,n" << i << "_z_m";
  out << '\n';
}

void write_trajectory_row(std::ostream& out, const physics::State& s) {
  out << s.time;
  for (Eigen::Index i = 0; i < s.x.size(); ++i) out << ',' << s.x[i];
  out << '\n';
}

// The neural side of a run: the circuit on its backend, the encoder and the
// closed loop, and the neuron and muscle traces.
struct NeuralRig {
  neural::Circuit circuit;
  std::unique_ptr<neural::NeuralBackend> backend;
  neural::RtlHostPort* rtl = nullptr;  // when the backend is the RTL
  std::unique_ptr<neural::SensoryEncoder> encoder;
  std::unique_ptr<neural::ClosedLoop> loop;
  std::ofstream neurons;
  std::ofstream muscles;
};

std::unique_ptr<NeuralRig> make_rig(const Scene& scene, const RunOptions& options, const physics::Model& model,
                                    physics::State& state, physics::Stepper& stepper, const fs::path& dir,
                                    const std::string& backend) {
  const NeuralDriver& nd = scene.neural;
  auto rig = std::make_unique<NeuralRig>();
  rig->circuit = scene_circuit(scene);
  if (scene.touches.empty()) rig->circuit.touch.clear();  // no channel without a stimulus that drives it
  if (nd.fault_hang_at_step > 0 && backend == "float")
    throw SceneError(scene.source + ": driver.fault_hang_at_step: needs the rtl or hls backend (float has no engine)");
  if (!options.trace_fst.empty() && backend != "rtl")
    throw SceneError("--trace: needs the rtl backend (this run uses " + backend + ")");
  neural::RtlOptions ro;
  ro.trace_fst = options.trace_fst;
  ro.tracing = false;  // configuration is not part of the window
  rig->backend = neural::make_backend(backend, rig->circuit.network, nd.neural_dt, ro);
  rig->rtl = neural::rtl_port(*rig->backend);
  neural::SensoryParams sp;
  sp.stretch_gain_mV = nd.stretch_gain_mV;
  sp.command_mV = nd.command_mV;
  sp.command = nd.command;
  rig->encoder = std::make_unique<neural::SensoryEncoder>(model, rig->circuit, sp);
  neural::LoopSettings ls;
  ls.physics_steps_per_neural_step = static_cast<int>(std::llround(nd.neural_dt / scene.physics.dt));
  ls.muscle_gain = nd.muscle_gain;
  rig->loop = std::make_unique<neural::ClosedLoop>(model, state, stepper, *rig->backend, *rig->encoder, ls);

  rig->neurons.open(dir / "neurons.csv");
  rig->muscles.open(dir / "muscles.csv");
  rig->neurons << std::setprecision(9) << "time_s";
  for (const neural::Neuron& n : rig->circuit.network.neurons) rig->neurons << ',' << n.name << "_mV";
  rig->neurons << '\n';
  rig->muscles << std::setprecision(9) << "time_s";
  for (const std::string& m : physics::muscle_names()) rig->muscles << ',' << m;
  rig->muscles << '\n';
  return rig;
}

void write_neural_row(NeuralRig& rig, double t) {
  rig.neurons << t;
  for (int i = 0; i < rig.backend->neuron_count(); ++i) rig.neurons << ',' << rig.backend->potential_mV(i);
  rig.neurons << '\n';
  rig.muscles << t;
  for (int m = 0; m < physics::kMuscleCount; ++m) rig.muscles << ',' << rig.backend->theta(m);
  rig.muscles << '\n';
}

}  // namespace

RunSummary run_scene(const Scene& scene, const fs::path& out_dir, const RunOptions& options) {
  check_output_dir(out_dir);
  const physics::Model model = physics::Model::worm(scene.physics);
  physics::State state = model.initial_state(scene.pose);
  physics::Stepper stepper(model);
  StagingDir staging(out_dir);
  std::ofstream trajectory(staging.path() / "trajectory.csv");
  trajectory << std::setprecision(9);
  write_trajectory_header(trajectory, model.node_count());
  write_trajectory_row(trajectory, state);
  std::vector<physics::MidlineFrame> frames{midline(model, state)};
  const Eigen::Vector2d heading(std::cos(scene.pose.heading), std::sin(scene.pose.heading));

  const NeuralDriver& nd = scene.neural;
  if (!nd.enabled && !options.backend.empty())
    throw SceneError("--backend: " + scene.source + " has no neural engine (driver.type is sine)");
  if (!nd.enabled && !options.trace_fst.empty())
    throw SceneError("--trace: " + scene.source + " has no neural engine (driver.type is sine)");
  const std::string backend = options.backend.empty() ? nd.backend : options.backend;
  // The waveform is written beside its final name and renamed on success.
  RunOptions rig_options = options;
  if (!options.trace_fst.empty()) rig_options.trace_fst = options.trace_fst + ".partial";
  struct PartialTrace {
    std::string path;
    ~PartialTrace() {
      std::error_code ignored;
      if (!path.empty()) fs::remove(path, ignored);
    }
  } partial_trace{rig_options.trace_fst};
  std::unique_ptr<NeuralRig> rig;
  if (nd.enabled) rig = make_rig(scene, rig_options, model, state, stepper, staging.path(), backend);
  // One tick is one neural step (and its physics steps) or one physics step.
  const int per_tick = nd.enabled ? static_cast<int>(std::llround(nd.neural_dt / scene.physics.dt)) : 1;
  const auto ticks = static_cast<std::int64_t>(std::llround(scene.run.duration / (per_tick * scene.physics.dt)));
  const std::int64_t steps = ticks * per_tick;

  RunSummary summary;
  summary.deadline_slack_ns = nd.enabled ? 1e9 * nd.neural_dt : 0.0;
  bool warned_deadline = false;
  double linear_iterations = 0.0;
  const auto start = std::chrono::steady_clock::now();
  std::ofstream stimuli;
  if (!scene.touches.empty()) {
    stimuli.open(staging.path() / "stimuli.csv");
    stimuli << std::setprecision(9) << "time_s,stimulus,kind,event,position,anterior_uN,posterior_uN\n";
  }
  TouchForce touch;
  std::vector<char> active(scene.touches.size(), 0);  // each stimulus on at the last sample
  for (std::int64_t tick = 0; tick < ticks; ++tick) {
    if (rig) {
      const double t = state.time;
      // What the touch sensors feel at this step's sample. Every onset and
      // end is logged, even of a touch that leaves the sum unchanged (a
      // 0 uN control).
      const TouchForce now = touch_at(scene.touches, t);
      for (std::size_t i = 0; i < scene.touches.size(); ++i) {
        const TouchStimulus& s = scene.touches[i];
        const bool on = t >= s.time && t < s.time + s.duration;
        if (on == (active[i] != 0)) continue;
        active[i] = on;
        stimuli << t << ',' << i << ",touch," << (on ? "on," : "off,") << s.position << ',' << now.anterior_uN << ','
                << now.posterior_uN << '\n';
      }
      if (now.anterior_uN != touch.anterior_uN || now.posterior_uN != touch.posterior_uN) {
        touch = now;
        rig->loop->set_touch(touch.anterior_uN, touch.posterior_uN);
      }
      if (rig->rtl && !options.trace_fst.empty()) rig->rtl->set_tracing(t >= options.trace_from && t <= options.trace_to);
      if (nd.fault_hang_at_step == tick + 1)
        static_cast<neural::FixedPointBackend&>(*rig->backend).port().arm_hang_fault();
      try {
        rig->loop->advance();
      } catch (const hls::EngineHangError& e) {
        throw std::runtime_error(scene.source + ": neural step " + std::to_string(tick + 1) + " at t = " + std::to_string(t) +
                                 " s: " + e.what());
      }
      const std::uint32_t cycles = rig->backend->last_step_cycles();
      summary.cycles_per_step = std::max(summary.cycles_per_step, cycles);
      summary.engine_cycles += cycles;
      if (backend != "float") {
        const double slack = 1e9 * nd.neural_dt - 1e9 * cycles / nd.fpga_clock_hz;
        summary.deadline_slack_ns = std::min(summary.deadline_slack_ns, slack);
        if (slack < 0.0) {
          const std::string what = "neural step " + std::to_string(tick + 1) + " needs " + std::to_string(cycles) +
                                   " cycles = " + std::to_string(1e9 * cycles / nd.fpga_clock_hz) +
                                   " ns at the FPGA clock, more than the neural dt of " +
                                   std::to_string(1e9 * nd.neural_dt) + " ns";
          if (nd.require_realtime_hardware)
            throw std::runtime_error(scene.source + ": driver.require_realtime_hardware: " + what);
          if (!warned_deadline && options.on_warning) options.on_warning(what + " (real-time hardware would miss it)");
          warned_deadline = true;
        }
      }
      write_neural_row(*rig, t);
    } else {
      state.theta = physics::sine_theta(scene.driver, state.time);
      stepper.step(state);
    }
    summary.max_contacts = std::max(summary.max_contacts, static_cast<int>(state.contact_nodes.size()));
    summary.max_contact_sweeps = std::max(summary.max_contact_sweeps, state.contact_sweeps);
    if (!state.contact_converged) ++summary.unconverged_contact_steps;
    linear_iterations += state.linear_iterations;
    const std::int64_t done = (tick + 1) * per_tick;
    if (done % scene.run.trajectory_every == 0 || done == steps) {
      write_trajectory_row(trajectory, state);
      frames.push_back(midline(model, state));
      if (options.on_frame) options.on_frame(state.time);
    }
  }
  const auto stop = std::chrono::steady_clock::now();
  if (stimuli.is_open()) {
    stimuli.close();
    if (!stimuli) throw std::runtime_error((staging.path() / "stimuli.csv").string() + ": write failed");
  }
  trajectory.close();
  if (!trajectory) throw std::runtime_error((staging.path() / "trajectory.csv").string() + ": write failed");
  if (rig) {
    rig->neurons.close();
    rig->muscles.close();
    if (!rig->neurons || !rig->muscles) throw std::runtime_error(staging.path().string() + ": write failed");
    summary.backend = backend;
    summary.circuit = rig->circuit.name;
    summary.neural_steps = ticks;
    summary.saturations = rig->backend->saturations();
  }
  summary.steps = steps;
  summary.sim_seconds = state.time;
  summary.wall_seconds = std::chrono::duration<double>(stop - start).count();
  summary.realtime_factor = summary.wall_seconds > 0 ? summary.sim_seconds / summary.wall_seconds : 0.0;
  summary.mean_linear_iterations = steps > 0 ? linear_iterations / static_cast<double>(steps) : 0.0;
  summary.gait = physics::measure_gait(frames, heading);
  summary.body_length_m = scene.physics.body.length;
  // Only what the simulation determines: the same scene gives the same bytes.
  // Wall-clock figures go to the terminal (lockworm run prints them).
  nlohmann::json j;
  j["scene"] = scene.source;
  j["sim_seconds"] = summary.sim_seconds;
  j["steps"] = summary.steps;
  j["distance_mm"] = 1e3 * summary.gait.distance_m;
  j["speed_mm_per_s"] = 1e3 * summary.gait.speed_m_per_s;
  // Net centroid displacement in any direction: a worm that turns (or swims
  // off its initial heading) still shows how far it got.
  j["displacement_mm"] =
      1e3 * (physics::wire_centroid(frames.back().points) - physics::wire_centroid(frames.front().points)).norm();
  j["frequency_hz"] = summary.gait.frequency_hz;
  j["wavelength_body_lengths"] = summary.gait.wavelength_body_lengths;
  j["wave_direction"] = summary.gait.wave_direction;
  j["integrator"] = physics::to_string(scene.physics.integrator);
  j["nodes"] = model.node_count();
  j["max_contacts"] = summary.max_contacts;
  j["max_contact_sweeps"] = summary.max_contact_sweeps;
  j["unconverged_contact_steps"] = summary.unconverged_contact_steps;
  j["mean_linear_iterations"] = summary.mean_linear_iterations;
  j["trajectory"] = {{"file", "trajectory.csv"}, {"every_steps", scene.run.trajectory_every},
                     {"columns", "time_s then x, y, z (m) of every node"}};
  if (rig) {
    j["backend"] = summary.backend;
    j["circuit"] = summary.circuit;
    j["neural_steps"] = summary.neural_steps;
    j["neural_dt_s"] = nd.neural_dt;
    j["rtl_cycles_per_step"] = summary.cycles_per_step;
    j["fpga_clock_mhz"] = 1e-6 * nd.fpga_clock_hz;
    j["deadline_slack_ns"] = backend == "float" ? nlohmann::json(nullptr) : nlohmann::json(summary.deadline_slack_ns);
    j["saturations"] = summary.saturations;
    j["neuron_count"] = rig->circuit.network.neurons.size();
    j["ablated"] = scene.neural.ablate;
    j["neurons"] = {{"file", "neurons.csv"}, {"columns", "time_s (the step's sample time) then V (mV) of every neuron"}};
    j["muscles"] = {{"file", "muscles.csv"},
                    {"columns", "time_s then engine theta (0..theta_max) of the 95 muscles; the body receives "
                                "muscle_gain x theta one neural step later"}};
  }
  if (!scene.touches.empty()) {
    nlohmann::json responses = nlohmann::json::array();
    for (const TouchStimulus& s : scene.touches) {
      const auto latency = reversal_latency(frames, s.time);
      responses.push_back({{"type", "touch"},
                           {"time_s", s.time},
                           {"position", s.position},
                           {"force_uN", s.force_uN},
                           {"reversal_latency_s", latency ? nlohmann::json(*latency) : nlohmann::json(nullptr)}});
    }
    j["stimuli"] = {{"file", "stimuli.csv"}, {"responses", responses}};
  }
  write_wcon(staging.path() / "trajectory.wcon", frames, scene.source);
  j["wcon"] = {{"file", "trajectory.wcon"}, {"points_per_midline", 49}};
  std::ofstream(staging.path() / "summary.json") << j.dump(2) << '\n';
  std::ofstream(staging.path() / "scene.resolved.json") << scene.resolved.dump(2) << '\n';
  if (!options.trace_fst.empty()) {
    rig.reset();  // closes the waveform
    fs::rename(partial_trace.path, options.trace_fst);
    partial_trace.path.clear();
  }
  if (options.before_commit) options.before_commit(staging.path());
  staging.commit();
  return summary;
}

}  // namespace lockworm::bridge
