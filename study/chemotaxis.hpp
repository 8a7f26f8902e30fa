// The chemotaxis plate assay (`lockworm bench chemotaxis`, issue 16 item 3),
// after Bargmann, Hartwieg & Horvitz 1993: N worms, each its own run of one
// scene with a chemical source, start where the scene puts the worm with
// headings drawn from the seed; after the assay's time each is scored near
// the source, near the control point (the source mirrored through the start,
// as the control spot sits across the plate from the attractant), or
// neither. Chemotaxis index CI = (near the source - near the control) / all
// worms, as the issue states Bargmann's index. Each worm's nose track, the
// fraction that reached the source and when, a CSV and an SVG of every track
// on the plate (study/plate_assay.hpp has what the assays share).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "study/plate_assay.hpp"

namespace lockworm::study {

struct ChemotaxisOptions : PlateOptions {
  ChemotaxisOptions() {
    scene = "scenes/chemotaxis.json";  // a neural scene with one chemical source
    csv = "chemotaxis.csv";
    svg = "chemotaxis.svg";
  }
  double score_radius_mm = 1.0;  // "near" the source or the control at the end
  double reach_mm = 0.5;         // the nose within this of the source: reached
};

struct ChemotaxisWorm : PlateTrack {
  double final_distance_mm = 0.0;  // nose to source at the end
  double final_control_distance_mm = 0.0;
  double closest_distance_mm = 0.0;
  std::optional<double> reached_s;  // first time the nose was within reach_mm of the source
  int score = 0;                    // +1 near the source, -1 near the control, 0 neither
};

struct ChemotaxisResult {
  std::vector<ChemotaxisWorm> worms;
  double source_mm[2] = {0.0, 0.0};
  double control_mm[2] = {0.0, 0.0};
  double start_mm[2] = {0.0, 0.0};
  bool repellent = false;
  double index = 0.0;  // the chemotaxis index
  double reached_fraction = 0.0;
};

// Runs the assay and writes the CSV and the SVG. Throws StudyError
// (study/tradeoffs.hpp) naming the option for a bad option or a scene
// without exactly one chemical source.
ChemotaxisResult run_chemotaxis(const ChemotaxisOptions& options);

// The CSV's header, in column order (the tests check it).
const std::vector<std::string>& chemotaxis_csv_columns();

}  // namespace lockworm::study
