// The gait adaptation sweep (`lockworm bench gait`, issue 15 item 2): one
// neural scene (scenes/crawl-neural.json by default), one circuit and one
// parameter set, run on one backend (hls) in a series of media from water
// to agar with nothing but the medium changed. The liquids are the scene
// schema's `liquid` medium (Gray & Hancock drag from the viscosity,
// scene/media.cpp); the last load is the scene's own agar medium (plate
// friction plus its resistive drag). Each run's frequency, wavelength and
// speed are those `lockworm run` would write to summary.json. Results: a
// CSV and an SVG plot of the three against the load on a log axis, with
// the published points beside them (docs/gait.csv, docs/gait.svg,
// docs/locomotion.md).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace lockworm::study {

struct GaitOptions {
  std::filesystem::path scene = "scenes/crawl-neural.json";  // must be neural, on agar
  // Liquid viscosities of the sweep (Pa s), water first; the agar point is
  // added after them. Empty: the defaults of gait.cpp (1 mPa s to 30 Pa s).
  std::vector<double> viscosities;
  double duration = 6.0;          // simulated s per load
  // One physics step for every load. The agar scenes step the body every
  // 4 ms, but in water already a 2 ms step lengthens the wave by 12 % and
  // slows the swim by 15 % against 1 ms (docs/performance.md), so the sweep
  // uses the step that holds at its fast end.
  double physics_dt_s = 1e-3;
  std::string backend = "hls";
  std::filesystem::path csv = "docs/gait.csv";
  std::filesystem::path svg = "docs/gait.svg";
  std::function<void(const std::string&)> on_progress;  // one line per finished load
};

struct GaitPoint {
  std::string medium;              // "liquid" or "agar"
  // The load on a common axis: a liquid's viscosity; for agar the viscosity
  // of the liquid whose normal drag per unit length equals agar's resistive
  // drag (its plate friction comes on top).
  double load_pa_s = 0.0;
  double drag_normal_pa_s = 0.0;   // resistive drag across the body per unit length
  double drag_tangential_pa_s = 0.0;
  bool diverged = false;
  std::string error;               // the divergence guard's message
  double frequency_hz = 0.0;       // 0: no undulation measured
  double wavelength_body_lengths = 0.0;
  double speed_mm_per_s = 0.0;
  double wave_direction = 0.0;     // +1 head to tail
};

// Runs the sweep and writes the CSV and the SVG. Throws StudyError
// (study/tradeoffs.hpp) for a bad option, naming it.
std::vector<GaitPoint> run_gait_sweep(const GaitOptions& options);

// The CSV's header, in column order (the tests check it).
const std::vector<std::string>& gait_csv_columns();

}  // namespace lockworm::study
