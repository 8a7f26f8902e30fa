// What the plate assays share (`lockworm bench chemotaxis`, `lockworm bench
// thermotaxis`, issue 16 item 3): N worms, each its own run of one scene,
// start where the scene puts the worm with headings drawn from the seed, and
// each worm's nose track comes back for the assay to score. Nothing in an
// assay steers the worm: what it measures is what the circuit does with what
// its sensory neurons sense.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "scene/scene.hpp"

namespace lockworm::study {

struct PlateOptions {
  std::filesystem::path scene;
  int worms = 10;
  std::uint64_t seed = 1;              // headings and each worm's run.seed
  double duration = 60.0;              // simulated s per worm
  std::string backend = "hls";
  std::vector<std::string> ablate;     // neurons or classes removed in every worm (driver.ablate)
  std::filesystem::path csv, svg;
  std::function<void(const std::string&)> on_progress;  // one line per finished worm
};

struct PlateTrack {
  int index = 0;
  double heading_deg = 0.0;           // the start heading drawn from the seed
  std::vector<double> t, x_mm, y_mm;  // the nose's track (from the run's WCON), a frame every 0.1 s
};

// Worm k's start heading: uniform on [0, 360) degrees, from the loop's
// counter-based normal sample of (seed, k) through the normal CDF, so each
// worm's heading depends on the seed and its index alone.
double start_heading_deg(std::uint64_t seed, int worm);

// Checks the options every assay shares and loads the scene (a neural one);
// throws StudyError naming the option.
scene::Scene load_plate_scene(const PlateOptions& options, const std::string& assay);

// Runs worm k of the assay and returns its track.
PlateTrack run_plate_worm(const PlateOptions& options, int k);

// An SVG of a plate in mm, y up, framed around the given points and every
// track: the assay adds its marks between begin and the tracks.
class PlateSvg {
 public:
  PlateSvg(const std::filesystem::path& file, const std::vector<PlateTrack>& tracks,
           const std::vector<std::pair<double, double>>& marks_mm, double pad_mm, const std::string& title);
  double x(double mm) const { return margin_ + (mm - lo_[0]) * scale_; }
  double y(double mm) const { return margin_ + size_ - (mm - lo_[1]) * scale_; }
  double scale() const { return scale_; }
  double lo(int axis) const { return lo_[axis]; }
  double hi(int axis) const { return lo_[axis] + size_ / scale_; }
  std::ofstream& out() { return out_; }
  // Every track (dots at the ends), the start, the caption; closes the file.
  void finish(const std::vector<PlateTrack>& tracks, double start_x_mm, double start_y_mm, const std::string& caption);

 private:
  std::filesystem::path file_;
  std::ofstream out_;
  double lo_[2] = {0.0, 0.0};
  double size_ = 560.0, margin_ = 40.0, scale_ = 1.0;
};

}  // namespace lockworm::study
