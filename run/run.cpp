#include "run/run.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <system_error>

#include "engine/factory.hpp"
#include "run/atomic_file.hpp"
#include "run/checkpoint.hpp"
#include "run/hdf5.hpp"
#include "run/rig.hpp"
#include "run/writer.hpp"
#include "bridge/closed_loop.hpp"
#include "scene/scene_model.hpp"
#include "run/wcon.hpp"
#include "scene/network_file.hpp"
#include "analysis/behaviour.hpp"
#include "analysis/responses.hpp"
#include "physics/forces.hpp"
#include "physics/integrator.hpp"
#include "physics/model.hpp"
#include "physics/sine_driver.hpp"

namespace lockworm::run {

using scene::NeuralDriver;
using scene::Scene;
using scene::SceneError;

namespace fs = std::filesystem;

namespace {

void check_output_dir(const fs::path& dir) {
  if (!fs::exists(dir)) return;
  if (!fs::is_directory(dir)) throw SceneError(dir.string() + ": --out exists and is not a folder");
  if (fs::is_empty(dir) || fs::exists(dir / "summary.json")) return;
  throw SceneError(dir.string() + ": --out is a non-empty folder that is not a lockworm output; refusing to replace it");
}

// The files of a run that it writes as it goes, in the staging folder.
// The midlines are the analysis's input (gait, responses, WCON), kept
// exactly, and read back at the end; the file is removed once the folder
// has become DIR (a checkpoint needs it until then).
constexpr const char* kMidlines = ".midlines.f64";
// With run.format "hdf5" the tables are datasets of this one file instead.
constexpr const char* kHdf5File = "run.h5";

const Column kTime{"time_s", "s"};

std::vector<Column> trajectory_columns(int nodes) {
  std::vector<Column> c{kTime};
  for (int i = 0; i < nodes; ++i)
    for (const char* axis : {"_x_m", "_y_m", "_z_m"}) c.push_back({"n" + std::to_string(i) + axis, "m"});
  return c;
}

std::vector<Column> midline_columns(std::size_t points) {
  std::vector<Column> c{kTime};
  for (std::size_t i = 0; i < points; ++i)
    for (const char* axis : {"_x_m", "_y_m"}) c.push_back({"p" + std::to_string(i) + axis, "m"});
  return c;
}

// The neural side of a run (run/rig.hpp), after the checks only a run makes.
std::unique_ptr<NeuralRig> make_rig(const Scene& scene, const RunOptions& options, const physics::Model& model,
                                    physics::State& state, physics::Stepper& stepper, const std::string& backend,
                                    std::optional<neural::Circuit> circuit) {
  const NeuralDriver& nd = scene.neural;
  if (nd.fault_hang_at_step > 0 && backend == "float")
    throw SceneError(scene.source + ": driver.fault_hang_at_step: needs the rtl or hls backend (float has no engine)");
  if (!options.trace_fst.empty() && backend != "rtl")
    throw SceneError("--trace: needs the rtl backend (this run uses " + backend + ")");
  RigOptions ro;
  ro.backend = backend;
  ro.rtl.trace_fst = options.trace_fst;
  ro.rtl.tracing = false;  // configuration is not part of the window
  ro.circuit = std::move(circuit);
  return make_neural_rig(scene, model, state, stepper, ro);
}

// One run of a scene, tick by tick. A tick is one neural step with its
// physics steps, or one physics step without an engine. Everything a tick
// depends on is a member, so that checkpoint() and restore() capture it
// whole, except the outputs: those are appended to their files in the
// staging folder as they come (memory stays flat with run length), and a
// checkpoint keeps where each of them stands.
class SceneRun {
 public:
  // `circuit`, when given, replaces the one the scene would build (resume).
  SceneRun(const Scene& scene, const std::string& backend, const RunOptions& options,
           std::optional<neural::Circuit> circuit = std::nullopt)
      : scene_(scene),
        options_(options),
        backend_(backend),
        model_(physics::Model::worm(scene.physics)),
        state_(model_.initial_state(scene.pose)),
        stepper_(model_),
        heading_(std::cos(scene.pose.heading), std::sin(scene.pose.heading)) {
    const NeuralDriver& nd = scene.neural;
    if (nd.enabled) rig_ = make_rig(scene, options, model_, state_, stepper_, backend, std::move(circuit));
    const scene::StepRatio ratio = scene::step_ratio(scene);
    per_tick_ = ratio.physics_per_neural;
    shared_ = ratio.neural_per_physics;
    // With several neural steps per physics step the run ends on a whole
    // physics step.
    ticks_ = shared_ == 1
                 ? static_cast<std::int64_t>(std::llround(scene.run.duration / (per_tick_ * scene.physics.dt)))
                 : static_cast<std::int64_t>(std::llround(scene.run.duration / scene.physics.dt)) * shared_;
    summary_.deadline_slack_ns = nd.enabled ? 1e9 * nd.neural_dt : 0.0;
    active_.assign(scene.stimuli.size(), 0);
    add_table("trajectory", trajectory_columns(model_.node_count()));
    midline_points_ = analysis::midline(model_, state_).points.size();
    outputs_.push_back({"midlines", kMidlines, false, TableFormat::f64, midline_columns(midline_points_)});
    if (has_stimuli())
      add_table("stimuli", {kTime,
                            {"stimulus", "", ColumnType::integer},
                            {"kind", "", ColumnType::text},
                            {"event", "", ColumnType::text},
                            {"position", ""},
                            {"force_uN", "uN"},
                            {"x_mm", "mm"},
                            {"y_mm", "mm"}});
    if (rig_) {
      std::vector<Column> neurons{kTime}, muscles{kTime};
      for (const neural::Neuron& n : rig_->circuit.network.neurons) neurons.push_back({n.name + "_mV", "mV"});
      // theta is the engine's activation, 0..theta_max, without a unit.
      for (const std::string& m : anatomy::muscle_names()) muscles.push_back({m, ""});
      add_table("neurons", neurons);
      add_table("muscles", muscles);
    }
    row_.resize(std::max({2 * midline_points_, static_cast<std::size_t>(anatomy::kMuscleCount),
                          rig_ ? rig_->circuit.network.neurons.size() : 0}));
  }

  // A run from the start: its tables are created in `dir` with the initial
  // state's row.
  void start(const fs::path& dir) {
    dir_ = dir;
    if (hdf5()) {
      h5_ = std::make_unique<Hdf5File>(Hdf5File::create(dir / kHdf5File));
      // What the datasets came from, in the file itself.
      h5_->set_attribute("scene", scene_.resolved.dump(2));
    }
    for (Output& o : outputs_)
      o.writer = o.in_hdf5 ? h5_->create_table(o.name, o.columns)
                           : create_table(o.format, dir / o.file, column_names(o.columns));
    record_frame();
  }

  std::int64_t tick() const { return tick_; }
  std::int64_t ticks() const { return ticks_; }
  double tick_seconds() const { return per_tick_ * scene_.physics.dt / shared_; }

  void advance() {
    const NeuralDriver& nd = scene_.neural;
    if (rig_) {
      const double t = rig_->loop->neural_time();
      log_onsets(t);
      if (rig_->rtl && !options_.trace_fst.empty())
        rig_->rtl->set_tracing(t >= options_.trace_from && t <= options_.trace_to);
      if (nd.fault_hang_at_step == tick_ + 1)
        rig_->backend->host_port()->arm_hang_fault();  // not float: make_rig checked it
      try {
        rig_->loop->advance();
      } catch (const hls::EngineHangError& e) {
        throw std::runtime_error(scene_.source + ": neural step " + std::to_string(tick_ + 1) + " at t = " +
                                 std::to_string(t) + " s: " + e.what());
      } catch (const engine::NeuralDivergenceError& e) {
        throw std::runtime_error(scene_.source + ": neural step " + std::to_string(tick_ + 1) + " at t = " +
                                 std::to_string(t) + " s: " + e.what());
      }
      const std::uint32_t cycles = rig_->backend->last_step_cycles();
      summary_.cycles_per_step = std::max(summary_.cycles_per_step, cycles);
      summary_.engine_cycles += cycles;
      if (backend_ != "float") {
        const double slack = 1e9 * nd.neural_dt - 1e9 * cycles / nd.fpga_clock_hz;
        summary_.deadline_slack_ns = std::min(summary_.deadline_slack_ns, slack);
        if (slack < 0.0) {
          const std::string what = "neural step " + std::to_string(tick_ + 1) + " needs " + std::to_string(cycles) +
                                   " cycles = " + std::to_string(1e9 * cycles / nd.fpga_clock_hz) +
                                   " ns at the FPGA clock, more than the neural dt of " +
                                   std::to_string(1e9 * nd.neural_dt) + " ns";
          if (nd.require_realtime_hardware)
            throw std::runtime_error(scene_.source + ": driver.require_realtime_hardware: " + what);
          if (!warned_deadline_ && options_.on_warning) options_.on_warning(what + " (real-time hardware would miss it)");
          warned_deadline_ = true;
        }
      }
      const int neurons = rig_->backend->neuron_count();
      for (int i = 0; i < neurons; ++i) row_[static_cast<std::size_t>(i)] = rig_->backend->potential_mV(i);
      table("neurons").append(t, std::span(row_).first(static_cast<std::size_t>(neurons)));
      for (int m = 0; m < anatomy::kMuscleCount; ++m) row_[static_cast<std::size_t>(m)] = rig_->backend->theta(m);
      table("muscles").append(t, std::span(row_).first(anatomy::kMuscleCount));
    } else {
      state_.theta = physics::sine_theta(scene_.driver, state_.time);
      stepper_.step(state_);
    }
    // With several neural steps per physics step only the last of them
    // steps the body: its figures are counted once.
    const bool stepped = (tick_ + 1) % shared_ == 0;
    summary_.max_contacts = std::max(summary_.max_contacts, static_cast<int>(state_.contact_nodes.size()));
    summary_.max_contact_sweeps = std::max(summary_.max_contact_sweeps, state_.contact_sweeps);
    summary_.worst_contact_residual = std::max(summary_.worst_contact_residual, state_.contact_residual);
    if (stepped && !state_.contact_converged) {
      // solver.on_unconverged "error" stops in the integrator; "warn" says so
      // once and counts every such step in the summary.
      if (summary_.unconverged_contact_steps++ == 0 && options_.on_warning)
        options_.on_warning("step " + std::to_string(state_.step) + " (t = " + std::to_string(state_.time) +
                            " s): the contact solve stopped at solver.contact_iterations (" +
                            std::to_string(scene_.physics.contact_iterations) + ") with complementarity residual " +
                            std::to_string(state_.contact_residual) + " > contact_tolerance " +
                            std::to_string(scene_.physics.contact_tolerance) +
                            "; summary.json counts every such step (unconverged_contact_steps)");
    }
    if (stepped) linear_iterations_ += state_.linear_iterations;
    ++tick_;
    const std::int64_t done = tick_ * per_tick_ / shared_;  // physics steps
    if ((stepped && done % scene_.run.trajectory_every == 0) || tick_ == ticks_) {
      record_frame();
      if (options_.on_frame) options_.on_frame(state_.time);
    }
    if (options_.on_status && (state_.time >= next_status_ || tick_ == ticks_)) {
      options_.on_status(state_.time, physics::kinetic_energy(model_, state_.v) +
                                          physics::potential_energy(model_, state_.x, state_.theta));
      while (next_status_ <= state_.time) next_status_ += options_.status_every;
    }
  }

  // The staging folder the tables are written to.
  const fs::path& dir() const { return dir_; }

  // The run's state for `file`: every table flushed, and where it stands,
  // with the staging folder named relative to the checkpoint's folder (the
  // two may move together).
  nlohmann::json checkpoint(const fs::path& file) {
    nlohmann::json j;
    j["scene_source"] = scene_.source;
    j["scene"] = scene_.resolved;
    j["backend"] = backend_;
    j["tick"] = tick_;
    j["ticks"] = ticks_;
    j["state"] = to_json(state_);
    j["run"] = {{"max_contacts", summary_.max_contacts},
                {"max_contact_sweeps", summary_.max_contact_sweeps},
                {"unconverged_contact_steps", summary_.unconverged_contact_steps},
                {"worst_contact_residual", summary_.worst_contact_residual},
                {"cycles_per_step", summary_.cycles_per_step},
                {"engine_cycles", summary_.engine_cycles},
                {"deadline_slack_ns", summary_.deadline_slack_ns},
                {"warned_deadline", warned_deadline_},
                {"linear_iterations", linear_iterations_},
                {"active", active_}};
    nlohmann::json tables = nlohmann::json::object();
    for (Output& o : outputs_) {
      const WriterPosition at = o.writer->flush();
      tables[o.file] = {{"rows", at.rows}, {"bytes", at.bytes}};
    }
    const fs::path folder =
        fs::absolute(dir_).lexically_normal().lexically_proximate(fs::absolute(file).parent_path().lexically_normal());
    j["outputs"] = {{"folder", folder.generic_string()}, {"tables", tables}};
    if (rig_) {
      // The circuit itself, as a network file: a resume must not depend on
      // the network file, the NeuroML2 file or the tables still being there
      // and unchanged (docs/scene.md, "Checkpoint and resume").
      std::ostringstream network;
      scene::write_network(rig_->circuit, "the circuit of a checkpointed run", network);
      j["network"] = network.str();
      j["loop"] = to_json(rig_->loop->snapshot());
      j["engine"] = to_json(rig_->backend->snapshot());
    }
    return j;
  }

  // Continues from checkpoint `file`: the state, and the tables in the
  // staging folder it names, cut back to where they stood. Every table is
  // checked before any is changed.
  void restore(const nlohmann::json& j, const fs::path& file) {
    const std::string what = file.string();
    if (j.at("ticks").get<std::int64_t>() != ticks_ || j.at("backend").get<std::string>() != backend_)
      throw CheckpointError(what + ": does not fit its own scene (ticks or backend differ)");
    tick_ = j.at("tick").get<std::int64_t>();
    if (tick_ < 0 || tick_ > ticks_) throw CheckpointError(what + ": tick " + std::to_string(tick_) + " out of range");
    state_ = state_from_json(j.at("state"), model_.node_count(), what);
    const nlohmann::json& r = j.at("run");
    summary_.max_contacts = r.at("max_contacts").get<int>();
    summary_.max_contact_sweeps = r.at("max_contact_sweeps").get<int>();
    summary_.unconverged_contact_steps = r.at("unconverged_contact_steps").get<std::int64_t>();
    summary_.worst_contact_residual = r.at("worst_contact_residual").get<double>();
    summary_.cycles_per_step = r.at("cycles_per_step").get<std::uint32_t>();
    summary_.engine_cycles = r.at("engine_cycles").get<std::uint64_t>();
    summary_.deadline_slack_ns = r.at("deadline_slack_ns").get<double>();
    warned_deadline_ = r.at("warned_deadline").get<bool>();
    linear_iterations_ = r.at("linear_iterations").get<double>();
    active_ = r.at("active").get<std::vector<char>>();
    if (active_.size() != scene_.stimuli.size()) throw CheckpointError(what + ": stimulus count differs from its scene");
    if (rig_) {
      rig_->loop->restore(loop_from_json(j.at("loop")));
      rig_->backend->restore(engine_from_json(j.at("engine")));
    }
    const nlohmann::json& out = j.at("outputs");
    dir_ = file.parent_path() / out.at("folder").get<std::string>();
    std::vector<WriterPosition> at;
    try {
      for (const Output& o : outputs_) {
        const nlohmann::json& t = out.at("tables").at(o.file);
        at.push_back({t.at("rows").get<std::uint64_t>(), t.at("bytes").get<std::uint64_t>()});
        check_table(dir_ / o.file, at.back());
      }
      for (std::size_t i = 0; i < outputs_.size(); ++i)
        outputs_[i].writer =
            reopen_table(outputs_[i].format, dir_ / outputs_[i].file, column_names(outputs_[i].columns), at[i]);
    } catch (const OutputError& e) {
      throw CheckpointError(what + ": " + e.what());
    }
  }

  // Closes the tables and writes the rest of the outputs (summary, WCON)
  // into the staging folder.
  RunSummary finish() {
    const NeuralDriver& nd = scene_.neural;
    for (Output& o : outputs_) {
      o.writer->flush();
      o.writer.reset();
    }
    if (h5_) {
      h5_->close();
      h5_.reset();
    }
    // The analyses walk the midlines on disk, so memory stays flat however
    // long the run. The file is not an output, but it stays in the staging
    // folder until the run is committed: a checkpoint needs it, and a run
    // that dies from here on (killed, or a full disk under the report) must
    // leave a checkpoint that still resumes.
    const analysis::MidlineRecord frames = midline_record();
    const fs::path dir = dir_;
    RunSummary summary = summary_;
    if (rig_) {
      summary.backend = backend_;
      summary.circuit = rig_->circuit.name;
      summary.neural_steps = ticks_;
      summary.saturations = rig_->backend->saturations();
    }
    summary.steps = ticks_ * per_tick_ / shared_;
    summary.sim_seconds = state_.time;
    summary.mean_linear_iterations =
        summary.steps > 0 ? linear_iterations_ / static_cast<double>(summary.steps) : 0.0;
    summary.gait = analysis::measure_gait_in_windows(frames, heading_);
    summary.body_length_m = scene_.physics.body.length;
    // Only what the simulation determines: the same scene gives the same bytes.
    // Wall-clock figures go to the terminal (lockworm run prints them).
    nlohmann::json j;
    j["scene"] = scene_.source;
    j["sim_seconds"] = summary.sim_seconds;
    j["steps"] = summary.steps;
    j["distance_mm"] = 1e3 * summary.gait.distance_m;
    j["speed_mm_per_s"] = 1e3 * summary.gait.speed_m_per_s;
    // Net centroid displacement in any direction: a worm that turns (or swims
    // off its initial heading) still shows how far it got.
    j["displacement_mm"] =
        1e3 * (analysis::wire_centroid(frames.back().points) - analysis::wire_centroid(frames.front().points)).norm();
    j["frequency_hz"] = summary.gait.frequency_hz;
    j["wavelength_body_lengths"] = summary.gait.wavelength_body_lengths;
    j["wave_direction"] = summary.gait.wave_direction;
    j["integrator"] = physics::to_string(scene_.physics.integrator);
    j["nodes"] = model_.node_count();
    j["max_contacts"] = summary.max_contacts;
    j["max_contact_sweeps"] = summary.max_contact_sweeps;
    j["unconverged_contact_steps"] = summary.unconverged_contact_steps;
    j["worst_contact_residual"] = summary.worst_contact_residual;
    j["mean_linear_iterations"] = summary.mean_linear_iterations;
    j["format"] = scene_.run.format;
    j["trajectory"] = where("trajectory");
    j["trajectory"]["every_steps"] = scene_.run.trajectory_every;
    j["trajectory"]["columns"] = "time_s then x, y, z (m) of every node";
    if (rig_) {
      j["backend"] = summary.backend;
      j["circuit"] = summary.circuit;
      j["neural_steps"] = summary.neural_steps;
      j["neural_dt_s"] = nd.neural_dt;
      j["rtl_cycles_per_step"] = summary.cycles_per_step;
      j["fpga_clock_mhz"] = 1e-6 * nd.fpga_clock_hz;
      j["deadline_slack_ns"] =
          backend_ == "float" ? nlohmann::json(nullptr) : nlohmann::json(summary.deadline_slack_ns);
      j["saturations"] = summary.saturations;
      j["neuron_count"] = rig_->circuit.network.neurons.size();
      j["ablated"] = nd.ablate;
      j["neurons"] = where("neurons");
      j["neurons"]["columns"] = "time_s (the step's sample time) then V (mV) of every neuron";
      j["muscles"] = where("muscles");
      j["muscles"]["columns"] =
          "time_s then engine theta (0..theta_max) of the 95 muscles; the body receives muscle_gain x theta one "
          "neural step later";
    }
    j["behaviour"] = behaviour_json(analysis::score_behaviour(frames));
    if (has_stimuli()) {
      j["stimuli"] = where("stimuli");
      j["stimuli"]["responses"] = responses(frames);
    }
    write_wcon(dir / "trajectory.wcon", frames, scene_.source);
    j["wcon"] = {{"file", "trajectory.wcon"}, {"points_per_midline", 49}};
    write_file_atomically(dir / "summary.json", j.dump(2) + '\n');
    write_file_atomically(dir / "scene.resolved.json", scene_.resolved.dump(2) + '\n');
    if (!options_.trace_fst.empty()) rig_.reset();  // closes the waveform
    return summary;
  }

 private:
  bool has_stimuli() const { return !scene_.stimuli.empty(); }
  bool hdf5() const { return scene_.run.format == "hdf5"; }

  struct Output {
    std::string name;  // the table: trajectory, neurons, ...
    std::string file;  // in the staging folder (run.h5 for a dataset of it)
    bool in_hdf5;      // the dataset /name of run.h5, not a file of its own
    TableFormat format;
    std::vector<Column> columns;
    std::unique_ptr<TableWriter> writer = nullptr;
  };

  // A table users read: NAME.csv, or the dataset /NAME of run.h5.
  void add_table(const std::string& name, std::vector<Column> columns) {
    if (hdf5())
      outputs_.push_back({name, kHdf5File, true, TableFormat::csv, std::move(columns)});
    else
      outputs_.push_back({name, name + ".csv", false, TableFormat::csv, std::move(columns)});
  }

  // Where summary.json says a table is.
  nlohmann::json where(const std::string& name) const {
    if (hdf5()) return {{"file", kHdf5File}, {"dataset", "/" + name}};
    return {{"file", name + ".csv"}};
  }

  TableWriter& table(std::string_view name) {
    for (Output& o : outputs_)
      if (o.name == name) return *o.writer;
    throw std::logic_error("no output " + std::string(name));
  }

  // A recorded frame: the trajectory row and the midline.
  void record_frame() {
    outputs_[0].writer->append(state_.time, std::span(state_.x.data(), static_cast<std::size_t>(state_.x.size())));
    const analysis::MidlineFrame f = analysis::midline(model_, state_);
    for (std::size_t p = 0; p < f.points.size(); ++p) {
      row_[2 * p] = f.points[p].x();
      row_[2 * p + 1] = f.points[p].y();
    }
    outputs_[1].writer->append(f.time, std::span(row_).first(2 * f.points.size()));
  }

  // Every onset and end, logged at the sample that first sees it, even of a
  // touch that leaves the sum unchanged (a 0 uN control); a field is on from
  // the first sample.
  void log_onsets(double t) {
    const auto cell = [](const std::optional<double>& v) { return v ? Cell(*v) : Cell(); };
    for (std::size_t i = 0; i < scene_.stimuli.size(); ++i) {
      const stimuli::Stimulus& s = *scene_.stimuli[i];
      const bool on = stimuli::active(s, t);
      if (on == (active_[i] != 0)) continue;
      active_[i] = on;
      const std::string label = s.label();
      const stimuli::Stimulus::LogColumns c = s.log_columns();
      const Cell row[] = {t,           static_cast<std::int64_t>(i), label,        on ? "on" : "off",
                          cell(c.position), cell(c.force_uN),       cell(c.x_mm), cell(c.y_mm)};
      table("stimuli").append(row);
    }
  }

  // Reversals, turns and the heading over time, as a tracker scores them
  // (analysis/behaviour.hpp).
  static nlohmann::json behaviour_json(const analysis::Behaviour& b) {
    nlohmann::json reversals = nlohmann::json::array(), turns = nlohmann::json::array();
    for (const analysis::Reversal& r : b.reversals)
      reversals.push_back({{"start_s", r.start_s},
                           {"end_s", r.end_s},
                           {"duration_s", r.end_s - r.start_s},
                           {"distance_mm", 1e3 * r.distance_m},
                           {"ended", r.ended}});
    for (const analysis::Turn& t : b.turns)
      turns.push_back({{"start_s", t.start_s},
                       {"end_s", t.end_s},
                       {"kind", analysis::to_string(t.kind)},
                       {"angle_deg", t.angle_deg}});
    nlohmann::json time = nlohmann::json::array(), deg = nlohmann::json::array();
    for (const analysis::HeadingSample& h : b.heading) {
      time.push_back(h.time_s);
      deg.push_back(h.heading_deg);
    }
    return {{"reversals", reversals},
            {"turns", turns},
            {"heading", {{"every_s", analysis::BehaviourOptions{}.heading_every_s},
                         {"columns", "time_s and heading_deg: the body's direction, posterior half to anterior "
                                     "half, counterclockwise from +x, unwrapped"},
                         {"time_s", time},
                         {"heading_deg", deg}}}};
  }

  // What each stimulus did, measured on the recorded midlines (the nose is
  // the head's ring centre, the first midline point).
  nlohmann::json responses(const analysis::MidlineRecord& frames) const {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& s : scene_.stimuli) out.push_back(s->response(frames));
    return out;
  }

  // The midlines recorded so far, read back frame by frame from the staging
  // folder each time an analysis walks them.
  analysis::MidlineRecord midline_record() const {
    const fs::path file = dir_ / kMidlines;
    const std::size_t points = midline_points_;
    auto walk = [file, points](const analysis::MidlineRecord::Visit& visit) {
      analysis::MidlineFrame f;
      f.points.resize(points);
      read_f64_rows(file, 1 + 2 * points, [&](std::span<const double> row) {
        f.time = row[0];
        for (std::size_t p = 0; p < points; ++p) f.points[p] = {row[1 + 2 * p], row[2 + 2 * p]};
        return visit(f);
      });
    };
    std::size_t count = 0;
    analysis::MidlineFrame first, last;
    walk([&](const analysis::MidlineFrame& f) {
      if (count++ == 0) first = f;
      last = f;
      return true;
    });
    return {walk, count, first, last};
  }

  const Scene& scene_;
  RunOptions options_;
  std::string backend_;
  physics::Model model_;
  physics::State state_;
  physics::Stepper stepper_;
  Eigen::Vector2d heading_;
  std::unique_ptr<NeuralRig> rig_;
  int per_tick_ = 1;  // physics steps per tick (a neural step, or a sine-driven physics step)
  int shared_ = 1;    // ticks per physics step (several neural steps per physics step)
  std::int64_t ticks_ = 0;
  std::int64_t tick_ = 0;
  std::vector<Output> outputs_;  // trajectory, midlines first
  std::unique_ptr<Hdf5File> h5_;  // run.h5, with run.format "hdf5"
  fs::path dir_;
  std::size_t midline_points_ = 0;
  std::vector<double> row_;  // one row of values, reused
  RunSummary summary_;  // the running maxima and sums; the rest is filled in by finish()
  bool warned_deadline_ = false;
  double next_status_ = 0.0;  // simulated time of the next on_status call
  double linear_iterations_ = 0.0;
  std::vector<char> active_;  // each stimulus on at the last sample
};

std::string run_backend(const Scene& scene, const RunOptions& options) {
  const NeuralDriver& nd = scene.neural;
  if (!nd.enabled && !options.backend.empty())
    throw SceneError("--backend: " + scene.source + " has no neural engine (driver.type is sine)");
  if (!nd.enabled && !options.trace_fst.empty())
    throw SceneError("--trace: " + scene.source + " has no neural engine (driver.type is sine)");
  if (!options.trace_fst.empty() && options.checkpoint_every > 0.0)
    throw SceneError("--trace: cannot be combined with --checkpoint-every (a waveform cannot be resumed)");
  // Resuming would cut each dataset back to its checkpoint, but a run killed
  // while HDF5 holds metadata in memory can leave run.h5 unreadable, and a
  // cut-back file is not byte-identical to an uninterrupted one.
  if (scene.run.format == "hdf5" && options.checkpoint_every > 0.0)
    throw SceneError("--checkpoint-every: " + scene.source +
                     " sets run.format \"hdf5\", which cannot be checkpointed (run.h5 cannot be resumed); allowed: "
                     "run.format \"csv\" with checkpoints, or hdf5 without");
  if (!(options.checkpoint_every >= 0.0) || !std::isfinite(options.checkpoint_every))
    throw SceneError("--checkpoint-every: must be a positive number of simulated seconds");
  if (nd.engine_formats && !options.backend.empty())
    if (const std::string why = engine::formats_error(options.backend, *nd.engine_formats); !why.empty())
      throw SceneError("--backend " + options.backend + ": " + scene.source + " sets driver.engine_formats; " + why);
  return options.backend.empty() ? nd.backend : options.backend;
}

// Runs `run` from its current tick to the end, checkpointing as asked, then
// completes its outputs in the staging folder and renames that to out_dir.
RunSummary complete(SceneRun& run, PendingPath& staging, const fs::path& out_dir, const RunOptions& options) {
  std::int64_t every = 0;
  if (options.checkpoint_every > 0.0) {
    every = std::llround(options.checkpoint_every / run.tick_seconds());
    if (every < 1)
      throw SceneError("--checkpoint-every: " + std::to_string(options.checkpoint_every) +
                       " s is shorter than one step of this scene (" + std::to_string(run.tick_seconds()) + " s)");
  }
  const fs::path checkpoint = checkpoint_path(out_dir);
  const auto start = std::chrono::steady_clock::now();
  const auto write_checkpoint = [&] {
    nlohmann::json j = run.checkpoint(checkpoint);
    j["checkpoint_every_s"] = options.checkpoint_every;
    write_checkpoint_file(checkpoint, j);
    staging.keep();  // the checkpoint needs it, however this run ends
    if (options.on_checkpoint) options.on_checkpoint(checkpoint);
  };
  while (run.tick() < run.ticks()) {
    run.advance();
    if (run.tick() == run.ticks()) break;
    if (every > 0 && run.tick() % every == 0) write_checkpoint();
    if (options.stop_requested && options.stop_requested()) {
      // A stop between the regular checkpoints loses nothing: one more is
      // written here, at the step the run stopped at.
      const double t = static_cast<double>(run.tick()) * run.tick_seconds();
      if (every > 0) {
        if (run.tick() % every != 0) write_checkpoint();
        throw RunInterrupted("stopped at " + std::to_string(t) + " s simulated; checkpoint " + checkpoint.string() +
                                 " written (continue with lockworm resume " + checkpoint.string() + ")",
                             checkpoint, t);
      }
      throw RunInterrupted("stopped at " + std::to_string(t) + " s simulated; no output written", {}, t);
    }
  }
  const auto stop = std::chrono::steady_clock::now();
  RunSummary summary = run.finish();
  summary.wall_seconds = std::chrono::duration<double>(stop - start).count();
  summary.realtime_factor = summary.wall_seconds > 0 ? summary.sim_seconds / summary.wall_seconds : 0.0;
  if (options.before_commit) options.before_commit(staging.partial());
  staging.commit();
  // The run is complete; its checkpoint is superseded by the outputs, and
  // the midlines it needed are no output.
  std::error_code ignored;
  if (every > 0) fs::remove(checkpoint, ignored);
  fs::remove(out_dir / kMidlines, ignored);
  return summary;
}

}  // namespace

RunSummary run_scene(const Scene& scene, const fs::path& out_dir, const RunOptions& options) {
  check_output_dir(out_dir);
  const std::string backend = run_backend(scene, options);
  // The waveform is written beside its final name and renamed on success.
  RunOptions run_options = options;
  std::optional<PendingPath> trace;
  if (!options.trace_fst.empty()) run_options.trace_fst = trace.emplace(options.trace_fst).partial().string();
  SceneRun run(scene, backend, run_options);
  // A run that checkpoints stages where its checkpoints say, and a fresh run
  // there makes an earlier checkpoint of DIR meaningless: both are replaced.
  const bool checkpointed = options.checkpoint_every > 0.0;
  PendingPath staging(out_dir, checkpointed ? checkpoint_outputs_path(out_dir) : fs::path());
  if (checkpointed) fs::remove(checkpoint_path(out_dir));
  fs::remove_all(staging.partial());
  fs::create_directories(staging.partial());
  run.start(staging.partial());
  RunSummary summary = complete(run, staging, out_dir, run_options);
  if (trace) trace->commit();
  return summary;
}

RunSummary resume_run(const fs::path& checkpoint_file, const fs::path& out_dir, const RunOptions& options) {
  const nlohmann::json j = read_checkpoint_file(checkpoint_file);
  if (!options.backend.empty() || !options.trace_fst.empty())
    throw SceneError("resume: --backend and --trace are fixed by the checkpoint's run");
  check_output_dir(out_dir);
  Scene scene;
  RunOptions run_options = options;
  std::optional<neural::Circuit> circuit;
  try {
    scene = scene::parse_scene(j.at("scene"), j.at("scene_source").get<std::string>());
    // Checkpoints from before the circuit was kept build it from the scene.
    if (j.contains("network"))
      circuit = scene::parse_network(j.at("network").get<std::string>(), checkpoint_file.string() + ": network");
    if (scene.neural.enabled) run_options.backend = j.at("backend").get<std::string>();
    if (run_options.checkpoint_every == 0.0) run_options.checkpoint_every = j.value("checkpoint_every_s", 0.0);
  } catch (const nlohmann::json::exception& e) {
    throw CheckpointError(checkpoint_file.string() + ": damaged checkpoint: " + e.what());
  }
  const std::string backend = run_backend(scene, run_options);
  SceneRun run(scene, backend, run_options, std::move(circuit));
  try {
    run.restore(j, checkpoint_file);
  } catch (const nlohmann::json::exception& e) {
    throw CheckpointError(checkpoint_file.string() + ": damaged checkpoint: " + e.what());
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(checkpoint_file.string() + ": " + e.what());
  }
  // The run goes on in the checkpoint's staging folder, which stays if it
  // fails (the checkpoint still fits it) and becomes out_dir if it ends.
  PendingPath staging(out_dir, run.dir());
  staging.keep();
  // A checkpoint kept elsewhere than beside DIR is the user's to remove.
  return complete(run, staging, out_dir, run_options);
}

}  // namespace lockworm::run
