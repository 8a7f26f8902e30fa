// The chemotaxis plate assay (`lockworm bench chemotaxis`, issue 16 item 3),
// after Bargmann, Hartwieg & Horvitz 1993: N worms, each its own run of one
// scene with a chemical source, start where the scene puts the worm with
// headings drawn from the seed; after the assay's time each is scored near
// the source, near the control point (the source mirrored through the start,
// as the control spot sits across the plate from the attractant), or
// neither. Chemotaxis index CI = (near the source - near the control) / all
// worms, as the issue states Bargmann's index. Each worm's nose track, the
// fraction that reached the source and when, a CSV and an SVG of every track
// on the plate. Nothing in the assay steers the worm: what it measures is
// what the circuit does with what its sensory neurons sense.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace lockworm::study {

struct ChemotaxisOptions {
  std::filesystem::path scene = "scenes/chemotaxis.json";  // a neural scene with one chemical source
  int worms = 10;
  std::uint64_t seed = 1;              // headings and each worm's run.seed
  double duration = 60.0;              // simulated s per worm
  double score_radius_mm = 1.0;        // "near" the source or the control at the end
  double reach_mm = 0.5;               // the nose within this of the source: reached
  std::string backend = "hls";
  std::vector<std::string> ablate;     // neurons or classes removed in every worm (driver.ablate)
  std::filesystem::path csv = "chemotaxis.csv";
  std::filesystem::path svg = "chemotaxis.svg";
  std::function<void(const std::string&)> on_progress;  // one line per finished worm
};

struct ChemotaxisWorm {
  int index = 0;
  double heading_deg = 0.0;            // the start heading drawn from the seed
  double final_distance_mm = 0.0;      // nose to source at the end
  double final_control_distance_mm = 0.0;
  double closest_distance_mm = 0.0;
  std::optional<double> reached_s;     // first time the nose was within reach_mm of the source
  int score = 0;                       // +1 near the source, -1 near the control, 0 neither
  std::vector<double> t, x_mm, y_mm;   // the nose's track (from the run's WCON)
};

struct ChemotaxisResult {
  std::vector<ChemotaxisWorm> worms;
  double source_mm[2] = {0.0, 0.0};
  double control_mm[2] = {0.0, 0.0};
  double start_mm[2] = {0.0, 0.0};
  bool repellent = false;
  double index = 0.0;                  // the chemotaxis index
  double reached_fraction = 0.0;
};

// Runs the assay and writes the CSV and the SVG. Throws StudyError
// (study/tradeoffs.hpp) naming the option for a bad option or a scene
// without exactly one chemical source.
ChemotaxisResult run_chemotaxis(const ChemotaxisOptions& options);

// The CSV's header, in column order (the tests check it).
const std::vector<std::string>& chemotaxis_csv_columns();

}  // namespace lockworm::study
