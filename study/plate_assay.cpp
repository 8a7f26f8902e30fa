#include "study/plate_assay.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "bridge/closed_loop.hpp"
#include "run/run.hpp"
#include "study/study_files.hpp"
#include "study/tradeoffs.hpp"

namespace lockworm::study {

namespace fs = std::filesystem;

double start_heading_deg(std::uint64_t seed, int worm) {
  const double z = bridge::noise_sample(seed, static_cast<std::uint64_t>(worm), 0);
  return std::fmod(360.0 * 0.5 * std::erfc(-z / std::sqrt(2.0)), 360.0);
}

scene::Scene load_plate_scene(const PlateOptions& options, const std::string& assay) {
  require_positive_duration(options.duration);
  if (options.worms < 1 || options.worms > 10000)
    throw StudyError("--worms: " + std::to_string(options.worms) + " is not allowed; allowed: 1..10000");
  return load_neural_scene(options.scene, assay);
}

PlateTrack run_plate_worm(const PlateOptions& options, int k) {
  PlateTrack w;
  w.index = k;
  w.heading_deg = start_heading_deg(options.seed, k);
  std::vector<std::string> settings = {
      "run.duration_s=" + nlohmann::json(options.duration).dump(),
      "worm.heading_deg=" + nlohmann::json(w.heading_deg).dump(),
      "run.seed=" + std::to_string((options.seed + static_cast<std::uint64_t>(k)) % 2147483647)};
  if (!options.ablate.empty()) settings.push_back("driver.ablate=" + nlohmann::json(options.ablate).dump());
  settings.push_back(trajectory_every_setting(options.scene, settings, 0.1));  // a track frame every 0.1 s
  const scene::Scene scene = scene::load_scene(options.scene, settings);
  const fs::path out = fs::temp_directory_path() / ("lockworm-plate-" + std::to_string(::getpid()) + "-" + std::to_string(k));
  fs::remove_all(out);
  run::RunOptions ro;
  ro.backend = options.backend;
  run::run_scene(scene, out, ro);
  // The nose is each midline's first point.
  std::ifstream in(out / "trajectory.wcon");
  const nlohmann::json doc = nlohmann::json::parse(in);
  const nlohmann::json& d = doc.at("data").at(0);
  const nlohmann::json &t = d.at("t"), &x = d.at("x"), &y = d.at("y");
  for (std::size_t i = 0; i < t.size(); ++i) {
    w.t.push_back(t[i].get<double>());
    w.x_mm.push_back(x[i].at(0).get<double>());
    w.y_mm.push_back(y[i].at(0).get<double>());
  }
  fs::remove_all(out);
  return w;
}

PlateSvg::PlateSvg(const fs::path& file, const std::vector<PlateTrack>& tracks,
                   const std::vector<std::pair<double, double>>& marks_mm, double pad_mm, const std::string& title)
    : file_(file), out_(file) {
  if (!out_) throw StudyError("--svg: cannot write " + file.string());
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  const auto extend = [&](double x, double y) {
    lo[0] = std::min(lo[0], x), hi[0] = std::max(hi[0], x);
    lo[1] = std::min(lo[1], y), hi[1] = std::max(hi[1], y);
  };
  for (const auto& [x, y] : marks_mm) extend(x, y);
  for (const PlateTrack& w : tracks)
    for (std::size_t i = 0; i < w.t.size(); ++i) extend(w.x_mm[i], w.y_mm[i]);
  lo_[0] = lo[0] - pad_mm, lo_[1] = lo[1] - pad_mm;
  scale_ = size_ / std::max(hi[0] - lo[0] + 2 * pad_mm, hi[1] - lo[1] + 2 * pad_mm);
  out_ << std::setprecision(5) << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << size_ + 2 * margin_
       << "\" height=\"" << size_ + 2 * margin_ + 40 << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
       << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"" << margin_
       << "\" y=\"22\" font-size=\"14\">" << title << "</text>\n";
}

void PlateSvg::finish(const std::vector<PlateTrack>& tracks, double start_x_mm, double start_y_mm,
                      const std::string& caption) {
  for (const PlateTrack& w : tracks) {
    if (w.t.empty()) continue;
    out_ << "<path d=\"";
    for (std::size_t i = 0; i < w.t.size(); ++i) out_ << (i == 0 ? "M" : " L") << x(w.x_mm[i]) << ' ' << y(w.y_mm[i]);
    out_ << "\" fill=\"none\" stroke=\"#1f77b4\" stroke-opacity=\"0.7\"/>\n"
         << "<circle cx=\"" << x(w.x_mm.back()) << "\" cy=\"" << y(w.y_mm.back()) << "\" r=\"2.5\" fill=\"#1f77b4\"/>\n";
  }
  out_ << "<circle cx=\"" << x(start_x_mm) << "\" cy=\"" << y(start_y_mm) << "\" r=\"3\" fill=\"black\"/>\n"
       << "<text x=\"" << margin_ << "\" y=\"" << size_ + 2 * margin_ + 20 << "\">" << caption << "</text>\n</svg>\n";
  out_.close();
  if (!out_) throw StudyError("--svg: write failed: " + file_.string());
}

}  // namespace lockworm::study
