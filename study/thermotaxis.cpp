#include "study/thermotaxis.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "stimuli/temperature.hpp"
#include "study/study_files.hpp"
#include "study/tradeoffs.hpp"

namespace lockworm::study {

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kColumns = {"worm",    "heading_deg", "start_C",           "final_C",
                                           "closest_K", "tracking_fraction", "ended_in_band"};

void write_csv(const fs::path& file, const ThermotaxisResult& r) {
  std::ofstream out = open_csv(file, kColumns);
  for (const ThermotaxisWorm& w : r.worms)
    out << w.index << ',' << w.heading_deg << ',' << w.start_C << ',' << w.final_C << ',' << w.closest_K << ','
        << w.tracking_fraction << ',' << (w.ended_in_band ? 1 : 0) << '\n';
  if (!out) throw StudyError("--csv: write failed: " + file.string());
}

void write_svg(const fs::path& file, const ThermotaxisResult& r, const ThermotaxisOptions& o,
               const stimuli::ThermalGradient& field) {
  std::vector<PlateTrack> tracks(r.worms.begin(), r.worms.end());
  std::ostringstream title;
  title << std::setprecision(3) << "Thermotaxis plate: " << r.worms.size() << " worms, |T - " << r.preferred_C
        << " C| from " << r.mean_start_offset_K << " to " << r.mean_final_offset_K << " K, tracking "
        << r.mean_tracking_fraction;
  PlateSvg svg(file, tracks, {{r.start_mm[0], r.start_mm[1]}}, 1.0, title.str());
  // The isotherms T = preferred and preferred +- band: lines across the
  // gradient, drawn across the whole frame.
  const Eigen::Vector2d g = field.gradient_C_per_m * 1e-3;  // C per mm
  const Eigen::Vector2d at = field.at * 1e3;
  const double reach = (svg.hi(0) - svg.lo(0)) + (svg.hi(1) - svg.lo(1));
  for (const double dT : {0.0, -o.band_K, o.band_K}) {
    const Eigen::Vector2d p = at + g * (r.preferred_C + dT - field.at_C) / g.squaredNorm();
    const Eigen::Vector2d along = Eigen::Vector2d(-g.y(), g.x()).normalized() * reach;
    const Eigen::Vector2d a = p - along, b = p + along;
    svg.out() << "<line x1=\"" << svg.x(a.x()) << "\" y1=\"" << svg.y(a.y()) << "\" x2=\"" << svg.x(b.x())
              << "\" y2=\"" << svg.y(b.y()) << "\" stroke=\"#d62728\"" << (dT == 0.0 ? "" : " stroke-dasharray=\"4 4\"")
              << "/>\n";
  }
  std::ostringstream caption;
  caption << o.scene.filename().string() << ", " << o.backend << ", " << o.duration
          << " s per worm; red: the cultivation isotherm, dashed: +-" << o.band_K << " K";
  svg.finish(tracks, r.start_mm[0], r.start_mm[1], caption.str());
}

}  // namespace

const std::vector<std::string>& thermotaxis_csv_columns() { return kColumns; }

ThermotaxisResult run_thermotaxis(const ThermotaxisOptions& options) {
  const scene::Scene base = load_plate_scene(options, "the assay");
  if (!(options.band_K > 0.0)) throw StudyError("--band must be positive (K)");
  const auto* field = stimuli::find_stimulus<stimuli::ThermalGradient>(base.stimuli);
  if (!field) throw StudyError("--scene: " + options.scene.string() + " has no temperature field (stimuli type temperature)");
  if (field->gradient_C_per_m.norm() == 0.0)
    throw StudyError("--scene: " + options.scene.string() + ": the temperature field has no gradient");
  require_output_folders({options.csv, options.svg});

  ThermotaxisResult r;
  r.preferred_C = field->preferred_C;
  const nlohmann::json& at = base.resolved["worm"]["position_mm"];
  r.start_mm[0] = at[0].get<double>(), r.start_mm[1] = at[1].get<double>();
  const auto temperature = [&](double x_mm, double y_mm) { return field->temperature_C({1e-3 * x_mm, 1e-3 * y_mm}); };
  int in_band = 0;
  for (int k = 0; k < options.worms; ++k) {
    ThermotaxisWorm w;
    static_cast<PlateTrack&>(w) = run_plate_worm(options, k);
    w.start_C = temperature(w.x_mm.front(), w.y_mm.front());
    w.final_C = temperature(w.x_mm.back(), w.y_mm.back());
    w.closest_K = 1e300;
    std::size_t second_half = 0, tracking = 0;
    for (std::size_t i = 0; i < w.t.size(); ++i) {
      const double off = std::abs(temperature(w.x_mm[i], w.y_mm[i]) - r.preferred_C);
      w.closest_K = std::min(w.closest_K, off);
      if (w.t[i] >= 0.5 * options.duration) {
        ++second_half;
        tracking += off <= options.band_K;
      }
    }
    w.tracking_fraction = second_half > 0 ? static_cast<double>(tracking) / static_cast<double>(second_half) : 0.0;
    w.ended_in_band = std::abs(w.final_C - r.preferred_C) <= options.band_K;
    in_band += w.ended_in_band;
    r.mean_start_offset_K += std::abs(w.start_C - r.preferred_C) / options.worms;
    r.mean_final_offset_K += std::abs(w.final_C - r.preferred_C) / options.worms;
    r.mean_tracking_fraction += w.tracking_fraction / options.worms;
    if (options.on_progress) {
      std::ostringstream line;
      line << "worm " << k << " (heading " << w.heading_deg << " deg): " << w.start_C << " -> " << w.final_C
           << " C (cultivated at " << r.preferred_C << " C), tracking " << w.tracking_fraction;
      options.on_progress(line.str());
    }
    r.worms.push_back(std::move(w));
  }
  r.in_band_fraction = static_cast<double>(in_band) / options.worms;
  write_csv(options.csv, r);
  write_svg(options.svg, r, options, *field);
  return r;
}

}  // namespace lockworm::study
