#include "study/tradeoffs.hpp"

#include "study/study_files.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "run/rig.hpp"
#include "hls/lw_host_port.hpp"
#include "bridge/closed_loop.hpp"
#include "scene/scene_model.hpp"
#include "analysis/gait.hpp"
#include "physics/integrator.hpp"
#include "physics/model.hpp"

namespace lockworm::study {

namespace {

namespace fs = std::filesystem;
using physics::FemMode;
using physics::IntegratorKind;

// Every run is sampled on this grid; every dt of the study divides it
// (0.5 to 10 ms, and the agar scenes' 4 ms physics step).
constexpr double kSamplePeriod = 0.02;  // s
// Body positions of the curvature kymograph, as fractions of the arc
// length (cell centres), the same for every resolution.
constexpr int kKymographPoints = 24;

// The knobs a setting turns. Everything else comes from the scene.
struct Knobs {
  std::string backend = "float";
  IntegratorKind integrator = IntegratorKind::implicit_euler_cholmod;
  double dt = 5e-4;
  double neural_dt = 5e-4;
  double cg_tolerance = 1e-10;
  int rings = 50;
  int nodes_per_ring = 4;
  FemMode fem = FemMode::corotational;
  int contact_iterations = 100;
  // The fixed-point engine's word widths (hls only); none: the defaults.
  std::optional<hls::Formats> formats;
};

struct Setting {
  std::string axis;
  std::string name;
  Knobs knobs;
};

// A coarser physics step takes the neural step with it (the "physics dt"
// axis); the "physics dt under the neural step" axis keeps the neural step,
// several of which then share one physics step (docs/bridge.md).
Knobs with_dt(Knobs k, double dt) {
  k.dt = dt;
  if (k.neural_dt < dt) k.neural_dt = dt;
  return k;
}

std::string sci(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

std::vector<Setting> settings(bool quick) {
  std::vector<Setting> s;
  Knobs ref;
  if (quick) {  // small enough for a test: 13 rings, 0.5 ms
    ref.rings = 13;
    s.push_back({"reference", "reference", ref});
    // 2 ms, not more: the neural step follows the physics step, and past
    // about 2.5 ms the float backend's forward Euler diverges on AVB.
    for (double dt : {1e-3, 2e-3}) s.push_back({"physics dt", "dt " + sci(dt), with_dt(ref, dt)});
    Knobs hls = ref;
    hls.backend = "hls";
    s.push_back({"neural backend", "hls", hls});
    Knobs narrow = hls;
    narrow.formats = hls::Formats{.v_frac = 4, .k_frac = 8};
    s.push_back({"word widths", "hls " + hls::format_name(*narrow.formats), narrow});
    Knobs off = ref;
    off.fem = FemMode::off;
    s.push_back({"FEM", "fem off", off});
    return s;
  }
  s.push_back({"reference", "reference", ref});
  for (double dt : {1e-3, 2e-3, 5e-3, 1e-2}) s.push_back({"physics dt", "dt " + sci(dt), with_dt(ref, dt)});
  for (double dt : {1e-3, 2e-3, 4e-3}) {
    Knobs k = ref;
    k.dt = dt;
    s.push_back({"physics dt under the neural step", "dt " + sci(dt) + ", neural dt " + sci(ref.neural_dt), k});
  }
  for (double tol : {1e-2, 1e-6}) {
    Knobs k = ref;
    k.integrator = IntegratorKind::implicit_euler_cg;
    k.cg_tolerance = tol;
    s.push_back({"integrator", "cg " + sci(tol), k});
  }
  {
    Knobs k = ref;
    k.integrator = IntegratorKind::symplectic_euler;
    s.push_back({"integrator", "symplectic", k});
  }
  for (auto [rings, per] : {std::pair{13, 4}, std::pair{25, 4}, std::pair{25, 8}}) {
    Knobs k = ref;
    k.rings = rings;
    k.nodes_per_ring = per;
    s.push_back({"body resolution", std::to_string(rings) + "x" + std::to_string(per), k});
  }
  for (FemMode m : {FemMode::linear, FemMode::off}) {
    Knobs k = ref;
    k.fem = m;
    s.push_back({"FEM", std::string("fem ") + physics::to_string(m), k});
  }
  for (int it : {10, 30}) {
    Knobs k = ref;
    k.contact_iterations = it;
    s.push_back({"contact iterations", "contact " + std::to_string(it), k});
  }
  for (double nd : {1e-3, 5e-3}) {
    Knobs k = ref;
    k.neural_dt = nd;
    s.push_back({"neural dt", "neural dt " + sci(nd), k});
  }
  for (const char* b : {"hls", "rtl"}) {
    Knobs k = ref;
    k.backend = b;
    s.push_back({"neural backend", b, k});
  }
  // The engine's fraction bits (docs/neural-engine.md) on the hls twin,
  // around the FPGA build's V Q7.8 / K Q1.14 (the hls row above).
  for (auto [v, kf] : {std::pair{4, 8}, std::pair{6, 10}, std::pair{10, 16}, std::pair{12, 19}}) {
    Knobs k = ref;
    k.backend = "hls";
    k.formats = hls::Formats{.v_frac = v, .k_frac = kf};
    s.push_back({"word widths", "hls " + hls::format_name(*k.formats), k});
  }
  // The scene's own settings (crawl-neural.json: a 4 ms physics step under
  // the 1 ms neural step, 25 x 4, corotational, 100 sweeps) on the
  // fixed-point twin, the defaults before them (a 2 ms physics step, and
  // before that one 1 ms physics step per neural step), then cheaper
  // variants.
  Knobs defaults;
  defaults.backend = "hls";
  defaults.dt = 4e-3;  // four 1 ms neural steps per physics step
  defaults.neural_dt = 1e-3;
  defaults.rings = 25;
  defaults.contact_iterations = 100;
  s.push_back({"combined", "scene defaults (hls)", defaults});
  for (double dt : {2e-3, 1e-3}) {
    Knobs earlier = defaults;
    earlier.dt = dt;
    s.push_back({"combined", "scene defaults, physics dt " + std::to_string(std::lround(dt * 1e3)) + " ms (hls)", earlier});
  }
  Knobs cheap = with_dt(defaults, 2e-3);
  cheap.rings = 13;
  cheap.contact_iterations = 30;
  s.push_back({"combined", "13x4 2 ms 30 sweeps", cheap});
  // Linear FEM at the 4 ms step fails the energy guard on the first step
  // (the body settling onto the floor on its side gains 0.77 of the
  // step's energy scale), so its row keeps the 2 ms step it had.
  Knobs lin = defaults;
  lin.dt = 2e-3;
  lin.fem = FemMode::linear;
  lin.contact_iterations = 30;
  s.push_back({"combined", "defaults linear FEM 2 ms 30 sweeps", lin});
  return s;
}

// What a run leaves for the comparison: the samples on the common grid.
struct Trace {
  std::vector<analysis::MidlineFrame> frames;
  std::vector<std::vector<double>> kymograph;  // per sample: curvature x length at the grid points
  std::vector<std::vector<double>> potentials; // per sample: V of every neuron (mV)
  double wall_seconds = 0.0;
  double cpu_seconds = 0.0;  // this thread's CPU time: robust to a loaded machine
  double sim_seconds = 0.0;
  std::optional<std::string> divergence;
};

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Curvature (times body length) at fixed fractions of the arc length, by
// linear interpolation between the interior midline points: a
// resolution-independent kymograph row.
std::vector<double> kymograph_row(const std::vector<Eigen::Vector2d>& pts, double body_length) {
  const std::vector<double> kappa = analysis::midline_curvature(pts);
  std::vector<double> arc(pts.size(), 0.0);
  for (std::size_t i = 1; i < pts.size(); ++i) arc[i] = arc[i - 1] + (pts[i] - pts[i - 1]).norm();
  const double total = arc.back();
  std::vector<double> row(kKymographPoints, 0.0);
  if (kappa.empty() || !(total > 0.0)) return row;
  for (int j = 0; j < kKymographPoints; ++j) {
    const double u = (j + 0.5) / kKymographPoints * total;
    // Interior point i + 1 of pts carries kappa[i].
    std::size_t i = 0;
    while (i + 1 < kappa.size() && arc[i + 2] < u) ++i;
    double value = kappa[i];
    if (i + 1 < kappa.size()) {
      const double a = arc[i + 1], b = arc[i + 2];
      const double w = std::clamp((u - a) / (b - a), 0.0, 1.0);
      value = (1.0 - w) * kappa[i] + w * kappa[i + 1];
    }
    row[static_cast<std::size_t>(j)] = value * body_length;
  }
  return row;
}

Trace run_setting(const scene::Scene& scene, const Knobs& knobs, double duration) {
  const physics::Model model = physics::Model::worm(scene.physics);
  physics::State state = model.initial_state(scene.pose);
  physics::Stepper stepper(model);
  run::RigOptions options;
  options.backend = knobs.backend;
  options.formats = knobs.formats;
  const auto rig = run::make_neural_rig(scene, model, state, stepper, options);
  const scene::NeuralDriver& nd = scene.neural;
  engine::NeuralBackend* const backend = rig->backend.get();
  bridge::ClosedLoop& loop = *rig->loop;
  const auto ticks = static_cast<std::int64_t>(std::llround(duration / nd.neural_dt));
  const auto ticks_per_sample = static_cast<std::int64_t>(std::llround(kSamplePeriod / nd.neural_dt));

  Trace t;
  auto sample = [&] {
    t.frames.push_back(analysis::midline(model, state));
    t.kymograph.push_back(kymograph_row(t.frames.back().points, scene.physics.body.length));
    std::vector<double> v(static_cast<std::size_t>(backend->neuron_count()));
    for (int i = 0; i < backend->neuron_count(); ++i) v[static_cast<std::size_t>(i)] = backend->potential_mV(i);
    t.potentials.push_back(std::move(v));
  };
  sample();
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = thread_cpu_seconds();
  try {
    for (std::int64_t k = 1; k <= ticks; ++k) {
      loop.advance();
      if (k % ticks_per_sample == 0) sample();
    }
  } catch (const physics::DivergenceError& e) {
    t.divergence = e.what();
  } catch (const engine::NeuralDivergenceError& e) {
    t.divergence = e.what();
  }
  t.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  t.cpu_seconds = thread_cpu_seconds() - cpu_start;
  t.sim_seconds = state.time;
  return t;
}

double rms_of(const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t s = 0; s < std::min(a.size(), b.size()); ++s)
    for (std::size_t i = 0; i < std::min(a[s].size(), b[s].size()); ++i) {
      const double d = a[s][i] - b[s][i];
      sum += d * d;
      ++n;
    }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

double pct(double value, double reference) {
  return reference != 0.0 ? 100.0 * std::abs(value - reference) / std::abs(reference) : 0.0;
}

const std::vector<std::string> kColumns = {
    "axis",          "setting",           "backend",         "engine_formats",     "integrator",         "dt_s",
    "neural_dt_s",   "cg_tolerance",      "rings",           "nodes_per_ring",     "fem",
    "contact_iterations", "status",       "wall_s",          "wall_per_sim_s",     "cost_ratio",
    "cpu_cost_ratio",
    "centroid_rms_um", "speed_mm_s",      "speed_error_pct", "frequency_hz",       "frequency_error_pct",
    "wavelength_body_lengths", "wavelength_error_pct", "kymograph_rms", "neuron_rms_mV"};

std::string csv_quote(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

void write_csv(const fs::path& file, const std::vector<SettingResult>& rows) {
  std::ofstream out = open_csv(file, kColumns);
  for (const SettingResult& r : rows) {
    out << csv_quote(r.axis) << ',' << csv_quote(r.name) << ',' << r.backend << ',' << csv_quote(r.engine_formats) << ','
        << r.integrator << ',' << r.dt
        << ',' << r.neural_dt << ',' << r.cg_tolerance << ',' << r.rings << ',' << r.nodes_per_ring << ',' << r.fem
        << ',' << r.contact_iterations << ',' << (r.diverged ? "diverged" : "ok") << ',' << r.wall_seconds << ','
        << r.wall_per_sim_second << ',' << r.cost_ratio << ',' << r.cpu_cost_ratio << ',';
    if (r.diverged) {
      out << ",,,,,,,,\n";  // no errors without a completed run
      continue;
    }
    out << r.centroid_rms_um << ',' << r.speed_mm_s << ',' << r.speed_error_pct << ',' << r.frequency_hz << ',';
    if (r.gait_detected)
      out << r.frequency_error_pct << ',' << r.wavelength << ',' << r.wavelength_error_pct;
    else
      out << ',' << r.wavelength << ',';
    out << ',' << r.kymograph_rms << ',' << r.neuron_rms_mV << '\n';
  }
  if (!out) throw StudyError("--csv: write failed: " + file.string());
}

// A log-log scatter of error (centroid RMS) against cost, the Pareto front
// (no other setting both cheaper and more accurate) joined by a line.
void write_svg(const fs::path& file, const std::vector<SettingResult>& rows) {
  std::vector<const SettingResult*> pts;
  for (const SettingResult& r : rows)
    if (!r.diverged && r.axis != "reference" && r.centroid_rms_um > 0.0 && r.cost_ratio > 0.0) pts.push_back(&r);
  const double W = 900, H = 560, left = 80, right = 250, top = 40, bottom = 60;
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const SettingResult* r : pts) {
    xmin = std::min(xmin, std::log10(r->cost_ratio));
    xmax = std::max(xmax, std::log10(r->cost_ratio));
    ymin = std::min(ymin, std::log10(r->centroid_rms_um));
    ymax = std::max(ymax, std::log10(r->centroid_rms_um));
  }
  xmin = std::min(xmin, 0.0);  // the reference's cost, 1
  if (pts.empty()) xmin = -1, xmax = 1, ymin = -1, ymax = 1;
  xmin = std::floor(xmin), xmax = std::ceil(xmax + 1e-9), ymin = std::floor(ymin), ymax = std::ceil(ymax + 1e-9);
  if (xmax <= xmin) xmax = xmin + 1;
  if (ymax <= ymin) ymax = ymin + 1;
  const auto X = [&](double ratio) { return left + (std::log10(ratio) - xmin) / (xmax - xmin) * (W - left - right); };
  const auto Y = [&](double um) { return top + (ymax - std::log10(um)) / (ymax - ymin) * (H - top - bottom); };
  const std::map<std::string, std::string> colour = {
      {"physics dt", "#1f77b4"}, {"integrator", "#d62728"},         {"body resolution", "#2ca02c"},
      {"FEM", "#9467bd"},        {"contact iterations", "#8c564b"}, {"neural dt", "#e377c2"},
      {"neural backend", "#7f7f7f"}, {"word widths", "#17becf"}, {"combined", "#ff7f0e"}};
  std::ofstream o(file);
  if (!o) throw StudyError("--svg: cannot write " + file.string());
  o << std::setprecision(5);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  o << "<text x=\"" << left << "\" y=\"22\" font-size=\"14\">Error against cost (each vs the reference, same run)</text>\n";
  for (int e = static_cast<int>(xmin); e <= static_cast<int>(xmax); ++e) {
    const double x = X(std::pow(10.0, e));
    o << "<line x1=\"" << x << "\" y1=\"" << top << "\" x2=\"" << x << "\" y2=\"" << H - bottom
      << "\" stroke=\"#ddd\"/><text x=\"" << x << "\" y=\"" << H - bottom + 16 << "\" text-anchor=\"middle\">1e" << e
      << "</text>\n";
  }
  for (int e = static_cast<int>(ymin); e <= static_cast<int>(ymax); ++e) {
    const double y = Y(std::pow(10.0, e));
    o << "<line x1=\"" << left << "\" y1=\"" << y << "\" x2=\"" << W - right << "\" y2=\"" << y
      << "\" stroke=\"#ddd\"/><text x=\"" << left - 6 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">1e" << e
      << "</text>\n";
  }
  o << "<text x=\"" << (left + W - right) / 2 << "\" y=\"" << H - 18
    << "\" text-anchor=\"middle\">wall time per simulated second / reference's</text>\n";
  o << "<text transform=\"translate(20," << (top + H - bottom) / 2
    << ") rotate(-90)\" text-anchor=\"middle\">centroid path RMS error (um)</text>\n";
  o << "<line x1=\"" << X(1.0) << "\" y1=\"" << top << "\" x2=\"" << X(1.0) << "\" y2=\"" << H - bottom
    << "\" stroke=\"#000\" stroke-dasharray=\"4 3\"/><text x=\"" << X(1.0) + 4 << "\" y=\"" << top + 12
    << "\">reference (error 0)</text>\n";
  // Pareto front: sorted by cost, keep each point more accurate than every cheaper one.
  std::vector<const SettingResult*> sorted = pts;
  std::sort(sorted.begin(), sorted.end(),
            [](const SettingResult* a, const SettingResult* b) { return a->cost_ratio < b->cost_ratio; });
  std::string path;
  double best = 1e300;
  for (const SettingResult* r : sorted)
    if (r->centroid_rms_um < best) {
      best = r->centroid_rms_um;
      std::ostringstream p;
      p << std::setprecision(5) << (path.empty() ? "M" : " L") << X(r->cost_ratio) << ' ' << Y(r->centroid_rms_um);
      path += p.str();
    }
  if (!path.empty()) o << "<path d=\"" << path << "\" fill=\"none\" stroke=\"#000\" stroke-width=\"1.2\"/>\n";
  for (const SettingResult* r : pts) {
    const auto c = colour.count(r->axis) ? colour.at(r->axis) : std::string("#000");
    o << "<circle cx=\"" << X(r->cost_ratio) << "\" cy=\"" << Y(r->centroid_rms_um) << "\" r=\"4\" fill=\"" << c
      << "\"/><text x=\"" << X(r->cost_ratio) + 6 << "\" y=\"" << Y(r->centroid_rms_um) - 4 << "\" fill=\"" << c
      << "\" font-size=\"9\">" << r->name << "</text>\n";
  }
  double ly = top + 10;
  for (const auto& [axis, c] : colour) {
    o << "<circle cx=\"" << W - right + 20 << "\" cy=\"" << ly << "\" r=\"4\" fill=\"" << c << "\"/><text x=\""
      << W - right + 30 << "\" y=\"" << ly + 4 << "\">" << axis << "</text>\n";
    ly += 18;
  }
  o << "<text x=\"" << W - right + 14 << "\" y=\"" << ly + 10 << "\">line: Pareto front</text>\n</svg>\n";
  if (!o) throw StudyError("--svg: write failed: " + file.string());
}

std::string fixed(double v, int digits) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << v;
  return o.str();
}
std::string general(double v, int digits = 3) {
  std::ostringstream o;
  o << std::setprecision(digits) << v;
  return o.str();
}

std::string markdown_section(const std::vector<SettingResult>& rows, const StudyOptions& options, double duration,
                             const fs::path& svg_for_md) {
  std::ostringstream m;
  const SettingResult& ref = rows.front();
  m << "<!-- tradeoffs:begin -->\n<!-- Written by `lockworm bench tradeoffs`; edit outside the markers. -->\n";
  m << "### Measured (" << options.scene.filename().string() << ", " << duration << " s simulated"
    << (options.quick ? ", --quick" : "") << ")\n\n";
  m << "Reference: " << ref.backend << " backend, " << ref.integrator << ", dt " << ref.dt << " s, neural dt "
    << ref.neural_dt << " s, " << ref.rings << " x " << ref.nodes_per_ring << " nodes, FEM " << ref.fem << ", "
    << ref.contact_iterations << " contact sweeps: " << general(ref.wall_per_sim_second) << " s of wall time per "
    << "simulated second; speed " << general(ref.speed_mm_s) << " mm/s, frequency " << general(ref.frequency_hz)
    << " Hz, wavelength " << general(ref.wavelength) << " body lengths.\n\n";
  m << "| axis | setting | cost (x ref) | CPU cost (x ref) | centroid RMS (um) | speed err % | freq err % | wavelength err % | "
       "kymograph RMS | neuron RMS (mV) |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const SettingResult& r : rows) {
    m << "| " << r.axis << " | " << r.name << " | " << fixed(r.cost_ratio, 3) << " | " << fixed(r.cpu_cost_ratio, 3)
      << " | ";
    if (r.diverged) {
      m << "diverged | | | | | |\n";
      continue;
    }
    m << general(r.centroid_rms_um) << " | " << general(r.speed_error_pct) << " | "
      << (r.gait_detected ? general(r.frequency_error_pct) : std::string("n/d")) << " | "
      << (r.gait_detected ? general(r.wavelength_error_pct) : std::string("n/d")) << " | "
      << general(r.kymograph_rms) << " | " << general(r.neuron_rms_mV) << " |\n";
  }
  std::vector<std::string> diverged;
  for (const SettingResult& r : rows)
    if (r.diverged) diverged.push_back(r.name + ": " + r.error);
  if (!diverged.empty()) {
    m << "\nDiverged (the run stopped with the divergence guard's error):\n\n";
    for (const std::string& d : diverged) m << "- " << d << "\n";
  }
  m << "\n![Error against cost](" << svg_for_md.generic_string() << ")\n<!-- tradeoffs:end -->\n";
  return m.str();
}

void write_markdown(const fs::path& file, const std::string& section) {
  std::string text;
  if (fs::exists(file)) {
    std::ifstream in(file);
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  const std::string begin = "<!-- tradeoffs:begin -->", end = "<!-- tradeoffs:end -->";
  const auto b = text.find(begin);
  const auto e = text.find(end);
  if (b != std::string::npos && e != std::string::npos && e > b) {
    std::size_t after = e + end.size();
    if (after < text.size() && text[after] == '\n') ++after;
    text = text.substr(0, b) + section + text.substr(after);
  } else {
    text += (text.empty() ? "# Speed against accuracy\n\n" : "\n") + section;
  }
  std::ofstream out(file);
  out << text;
  if (!out) throw StudyError("--md: cannot write " + file.string());
}

}  // namespace

const std::vector<std::string>& csv_columns() { return kColumns; }

std::vector<SettingResult> run_tradeoffs(const StudyOptions& options) {
  if (options.duration < 0.0 || !std::isfinite(options.duration))
    throw StudyError("--duration: " + std::to_string(options.duration) + " is not allowed; allowed: > 0 s");
  const double duration = options.duration > 0.0 ? options.duration : (options.quick ? 0.5 : 6.0);
  if (duration < 2 * kSamplePeriod)
    throw StudyError("--duration: " + std::to_string(duration) + " s is too short; allowed: at least " +
                     std::to_string(2 * kSamplePeriod) + " s");
  const scene::Scene base = load_neural_scene(options.scene, "the study");
  require_output_folders({options.csv, options.svg, options.markdown});

  std::vector<SettingResult> rows;
  std::optional<Trace> reference;
  for (const Setting& s : settings(options.quick)) {
    scene::Scene scene = base;
    physics::ModelParams& p = scene.physics;
    p.integrator = s.knobs.integrator;
    p.dt = s.knobs.dt;
    p.cg_tolerance = s.knobs.cg_tolerance;
    p.body.rings = s.knobs.rings;
    p.body.nodes_per_ring = s.knobs.nodes_per_ring;
    p.fem = s.knobs.fem;
    p.contact_iterations = s.knobs.contact_iterations;
    scene.neural.neural_dt = s.knobs.neural_dt;
    physics::validate(p);
    SettingResult r;
    r.axis = s.axis;
    r.name = s.name;
    r.backend = s.knobs.backend;
    if (s.knobs.formats) r.engine_formats = hls::format_name(*s.knobs.formats);
    else if (s.knobs.backend != "float") r.engine_formats = hls::format_name(hls::kDefaultFormats);
    r.integrator = physics::to_string(p.integrator);
    r.fem = physics::to_string(p.fem);
    r.dt = p.dt;
    r.neural_dt = scene.neural.neural_dt;
    r.cg_tolerance = p.integrator == IntegratorKind::implicit_euler_cg ? p.cg_tolerance : 0.0;
    r.rings = p.body.rings;
    r.nodes_per_ring = p.body.nodes_per_ring;
    r.contact_iterations = p.contact_iterations;
    const Trace t = run_setting(scene, s.knobs, duration);
    r.wall_seconds = t.wall_seconds;
    r.wall_per_sim_second = t.sim_seconds > 0.0 ? t.wall_seconds / t.sim_seconds : 0.0;
    r.cpu_per_sim_second = t.sim_seconds > 0.0 ? t.cpu_seconds / t.sim_seconds : 0.0;
    if (t.divergence) {
      r.diverged = true;
      r.error = *t.divergence;
      if (!reference) throw StudyError("the reference setting diverged: " + r.error);
    } else {
      const Eigen::Vector2d heading(std::cos(scene.pose.heading), std::sin(scene.pose.heading));
      const analysis::GaitMetrics g = analysis::measure_gait(t.frames, heading);
      r.speed_mm_s = 1e3 * g.speed_m_per_s;
      r.frequency_hz = g.frequency_hz;
      r.wavelength = g.wavelength_body_lengths;
      if (!reference) reference = t;
      const Trace& ref = *reference;
      if (ref.frames.size() != t.frames.size())
        throw StudyError(s.name + ": " + std::to_string(t.frames.size()) + " samples against the reference's " +
                         std::to_string(ref.frames.size()) + " (the time grids differ)");
      double sum = 0.0;
      for (std::size_t k = 0; k < t.frames.size(); ++k)
        sum += (analysis::wire_centroid(t.frames[k].points) - analysis::wire_centroid(ref.frames[k].points)).squaredNorm();
      r.centroid_rms_um = 1e6 * std::sqrt(sum / static_cast<double>(t.frames.size()));
      r.kymograph_rms = rms_of(t.kymograph, ref.kymograph);
      r.neuron_rms_mV = rms_of(t.potentials, ref.potentials);
      const SettingResult& rr = rows.empty() ? r : rows.front();
      r.speed_error_pct = pct(r.speed_mm_s, rr.speed_mm_s);
      r.gait_detected = r.frequency_hz > 0.0 && rr.frequency_hz > 0.0 && r.wavelength > 0.0 && rr.wavelength > 0.0;
      r.frequency_error_pct = r.gait_detected ? pct(r.frequency_hz, rr.frequency_hz) : 0.0;
      r.wavelength_error_pct = r.gait_detected ? pct(r.wavelength, rr.wavelength) : 0.0;
    }
    rows.push_back(r);
    rows.back().cost_ratio = rows.front().wall_per_sim_second > 0.0
                                 ? rows.back().wall_per_sim_second / rows.front().wall_per_sim_second
                                 : 0.0;
    rows.back().cpu_cost_ratio = rows.front().cpu_per_sim_second > 0.0
                                     ? rows.back().cpu_per_sim_second / rows.front().cpu_per_sim_second
                                     : 0.0;
    if (options.on_progress) {
      std::ostringstream line;
      line << s.axis << " / " << s.name << ": " << (r.diverged ? "diverged" : "ok") << ", cost "
           << general(rows.back().cost_ratio) << "x (CPU " << general(rows.back().cpu_cost_ratio) << "x), centroid RMS " << general(r.centroid_rms_um) << " um";
      options.on_progress(line.str());
    }
  }
  write_csv(options.csv, rows);
  write_svg(options.svg, rows);
  // The picture is referenced relative to the markdown file when both sit in one folder.
  std::error_code ec;
  fs::path svg_ref = fs::relative(options.svg, options.markdown.has_parent_path() ? options.markdown.parent_path()
                                                                                 : fs::path("."), ec);
  if (ec || svg_ref.empty()) svg_ref = options.svg;
  write_markdown(options.markdown, markdown_section(rows, options, duration, svg_ref));
  return rows;
}

}  // namespace lockworm::study
