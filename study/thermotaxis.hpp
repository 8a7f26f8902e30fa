// The thermotaxis plate assay (`lockworm bench thermotaxis`, the twin of the
// chemotaxis assay, issue 16 item 3), after Mori & Ohshima 1995: worms
// cultivated at one temperature move to it on a gradient and track its
// isotherm. N worms of one scene with a temperature field, each scored on
// its nose's track: how far from the cultivation temperature it started and
// ended, the closest it came, and the fraction of the run's second half it
// spent within band_K of it (isothermal tracking).
#pragma once

#include <string>
#include <vector>

#include "study/plate_assay.hpp"

namespace lockworm::study {

struct ThermotaxisOptions : PlateOptions {
  ThermotaxisOptions() {
    scene = "scenes/thermotaxis.json";  // a neural scene with a temperature field
    csv = "thermotaxis.csv";
    svg = "thermotaxis.svg";
  }
  double band_K = 0.5;  // "at" the cultivation temperature
};

struct ThermotaxisWorm : PlateTrack {
  double start_C = 0.0, final_C = 0.0;  // at the nose
  double closest_K = 0.0;               // the least |T - preferred| on the track
  double tracking_fraction = 0.0;       // of the frames in the second half, those within band_K
  bool ended_in_band = false;
};

struct ThermotaxisResult {
  std::vector<ThermotaxisWorm> worms;
  double preferred_C = 0.0;
  double start_mm[2] = {0.0, 0.0};
  double mean_start_offset_K = 0.0;  // mean |T - preferred| at the start and at the end
  double mean_final_offset_K = 0.0;
  double in_band_fraction = 0.0;     // of the worms, those that ended within band_K
  double mean_tracking_fraction = 0.0;
};

// Runs the assay and writes the CSV and the SVG. Throws StudyError naming
// the option for a bad option or a scene without a temperature field.
ThermotaxisResult run_thermotaxis(const ThermotaxisOptions& options);

const std::vector<std::string>& thermotaxis_csv_columns();

}  // namespace lockworm::study
