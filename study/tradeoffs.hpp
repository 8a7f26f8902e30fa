// The speed/accuracy trade-off study (`lockworm bench tradeoffs`, issue 7).
// One scene (scenes/crawl-neural.json by default) is run at a reference
// setting, the most accurate one the study affords, then with one knob
// changed at a time and with a few combined settings. Every run is sampled
// on the same time grid (every 10 ms of simulated time), and compared with
// the reference on it: centroid path, gait (speed, frequency, wavelength),
// the curvature kymograph on a common grid of body positions, and the
// neuron traces. Cost is the wall time per simulated second over the
// reference's, measured in the same process, one run after the other.
// Results: a CSV, an SVG Pareto plot and a markdown section
// (docs/tradeoffs.md, docs/tradeoffs.csv, docs/tradeoffs.svg).
#pragma once

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "scene/scene.hpp"

namespace lockworm::study {

class StudyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct StudyOptions {
  std::filesystem::path scene = "scenes/crawl-neural.json";
  bool quick = false;          // tiny durations, a few settings (tests)
  // s of simulated time; 0: 6 s (0.5 s quick). The gait's frequency needs
  // 1.5 periods of the ~0.4 Hz crawl: the 50-ring reference shows none that
  // measure_gait accepts in 4 s, and 0.42 Hz in 6 s.
  double duration = 0.0;
  std::filesystem::path csv = "docs/tradeoffs.csv";
  std::filesystem::path svg = "docs/tradeoffs.svg";
  // The study's section is written between the markers
  // <!-- tradeoffs:begin --> and <!-- tradeoffs:end --> of this file, so
  // the hand-written rest of the page survives a rerun; a file without the
  // markers (or no file) gets the section appended.
  std::filesystem::path markdown = "docs/tradeoffs.md";
  std::function<void(const std::string&)> on_progress;  // one line per finished run
};

// What one setting changes from the reference, and its measured figures.
struct SettingResult {
  std::string axis;      // "reference", "physics dt", ..., "combined"
  std::string name;      // short label
  std::string backend, integrator, fem;
  std::string engine_formats;  // fixed-point backends: e.g. "V Q7.8 / K Q1.14"; empty for float
  double dt = 0.0, neural_dt = 0.0, cg_tolerance = 0.0;
  int rings = 0, nodes_per_ring = 0, contact_iterations = 0;
  bool diverged = false;
  std::string error;     // the DivergenceError's message
  double wall_seconds = 0.0;
  double wall_per_sim_second = 0.0;
  double cost_ratio = 0.0;        // wall_per_sim_second over the reference's
  double cpu_per_sim_second = 0.0;
  double cpu_cost_ratio = 0.0;    // the same with the run's CPU time (the machine may be shared)
  double centroid_rms_um = 0.0;   // RMS distance of the centroids over the common grid
  double speed_mm_s = 0.0, frequency_hz = 0.0, wavelength = 0.0;
  double speed_error_pct = 0.0, frequency_error_pct = 0.0, wavelength_error_pct = 0.0;
  bool gait_detected = true;      // frequency and wavelength found (else their errors are not defined)
  double kymograph_rms = 0.0;     // RMS of curvature x body length over the grid of body positions
  double neuron_rms_mV = 0.0;
};

// Runs the study and writes the CSV, the SVG and the markdown section.
// Throws StudyError for a bad option (naming it) or an unreadable scene.
std::vector<SettingResult> run_tradeoffs(const StudyOptions& options);

// The CSV's header, in column order (the tests check it).
const std::vector<std::string>& csv_columns();

}  // namespace lockworm::study
