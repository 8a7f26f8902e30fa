#include "study/chemotaxis.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "stimuli/chemical.hpp"
#include "study/study_files.hpp"
#include "study/tradeoffs.hpp"

namespace lockworm::study {

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kColumns = {"worm",          "heading_deg",           "score",
                                           "final_distance_mm", "final_control_distance_mm", "closest_distance_mm",
                                           "reached",       "reached_s"};

double distance(const double a[2], double x, double y) { return std::hypot(x - a[0], y - a[1]); }

void write_csv(const fs::path& file, const ChemotaxisResult& r) {
  std::ofstream out = open_csv(file, kColumns);
  for (const ChemotaxisWorm& w : r.worms) {
    out << w.index << ',' << w.heading_deg << ',' << w.score << ',' << w.final_distance_mm << ','
        << w.final_control_distance_mm << ',' << w.closest_distance_mm << ',' << (w.reached_s ? 1 : 0) << ',';
    if (w.reached_s) out << *w.reached_s;
    out << '\n';
  }
  if (!out) throw StudyError("--csv: write failed: " + file.string());
}

void write_svg(const fs::path& file, const ChemotaxisResult& r, const ChemotaxisOptions& o) {
  std::vector<PlateTrack> tracks(r.worms.begin(), r.worms.end());
  std::ostringstream title;
  title << std::setprecision(3) << "Chemotaxis plate: " << r.worms.size() << " worms, CI " << r.index << ", reached "
        << r.reached_fraction;
  PlateSvg svg(file, tracks,
               {{r.source_mm[0], r.source_mm[1]}, {r.control_mm[0], r.control_mm[1]}, {r.start_mm[0], r.start_mm[1]}},
               o.score_radius_mm + 0.5, title.str());
  const auto circle = [&](const double c[2], const char* colour, const char* label) {
    const double radius = o.score_radius_mm * svg.scale();
    svg.out() << "<circle cx=\"" << svg.x(c[0]) << "\" cy=\"" << svg.y(c[1]) << "\" r=\"" << radius << "\" fill=\""
              << colour << "\" fill-opacity=\"0.15\" stroke=\"" << colour << "\"/>\n<text x=\"" << svg.x(c[0])
              << "\" y=\"" << svg.y(c[1]) - radius - 4 << "\" text-anchor=\"middle\">" << label << "</text>\n";
  };
  circle(r.source_mm, r.repellent ? "#d62728" : "#2ca02c", r.repellent ? "repellent" : "attractant");
  circle(r.control_mm, "#7f7f7f", "control");
  std::ostringstream caption;
  caption << o.scene.filename().string() << ", " << o.backend << ", " << o.duration
          << " s per worm; tracks of the nose, dots at the end; circles: the scoring radius " << o.score_radius_mm << " mm";
  svg.finish(tracks, r.start_mm[0], r.start_mm[1], caption.str());
}

}  // namespace

const std::vector<std::string>& chemotaxis_csv_columns() { return kColumns; }

ChemotaxisResult run_chemotaxis(const ChemotaxisOptions& options) {
  const scene::Scene base = load_plate_scene(options, "the assay");
  if (!(options.score_radius_mm > 0.0) || !(options.reach_mm > 0.0))
    throw StudyError("--radius and --reach must be positive (mm)");
  const stimuli::ChemicalSource* source = nullptr;
  for (const auto& s : base.stimuli)
    if (const auto* c = dynamic_cast<const stimuli::ChemicalSource*>(s.get())) {
      if (source)
        throw StudyError("--scene: " + options.scene.string() + " has more than one chemical source; the assay needs one");
      source = c;
    }
  if (!source) throw StudyError("--scene: " + options.scene.string() + " has no chemical source (stimuli type chemical)");
  require_output_folders({options.csv, options.svg});

  ChemotaxisResult r;
  r.repellent = source->repellent;
  r.source_mm[0] = 1e3 * source->at.x(), r.source_mm[1] = 1e3 * source->at.y();
  const nlohmann::json& at = base.resolved["worm"]["position_mm"];
  r.start_mm[0] = at[0].get<double>(), r.start_mm[1] = at[1].get<double>();
  for (int a = 0; a < 2; ++a) r.control_mm[a] = 2.0 * r.start_mm[a] - r.source_mm[a];

  int near_source = 0, near_control = 0, reached = 0;
  for (int k = 0; k < options.worms; ++k) {
    ChemotaxisWorm w;
    static_cast<PlateTrack&>(w) = run_plate_worm(options, k);
    w.closest_distance_mm = 1e300;
    for (std::size_t i = 0; i < w.t.size(); ++i) {
      const double d = distance(r.source_mm, w.x_mm[i], w.y_mm[i]);
      w.closest_distance_mm = std::min(w.closest_distance_mm, d);
      if (!w.reached_s && d <= options.reach_mm) w.reached_s = w.t[i];
    }
    w.final_distance_mm = distance(r.source_mm, w.x_mm.back(), w.y_mm.back());
    w.final_control_distance_mm = distance(r.control_mm, w.x_mm.back(), w.y_mm.back());
    w.score = w.final_distance_mm <= options.score_radius_mm           ? 1
              : w.final_control_distance_mm <= options.score_radius_mm ? -1
                                                                       : 0;
    near_source += w.score == 1;
    near_control += w.score == -1;
    reached += w.reached_s.has_value();
    if (options.on_progress) {
      std::ostringstream line;
      line << "worm " << k << " (heading " << w.heading_deg << " deg): " << w.final_distance_mm
           << " mm from the source at the end, closest " << w.closest_distance_mm << " mm"
           << (w.reached_s ? ", reached at " + std::to_string(*w.reached_s) + " s" : "");
      options.on_progress(line.str());
    }
    r.worms.push_back(std::move(w));
  }
  r.index = static_cast<double>(near_source - near_control) / options.worms;
  r.reached_fraction = static_cast<double>(reached) / options.worms;
  write_csv(options.csv, r);
  write_svg(options.svg, r, options);
  return r;
}

}  // namespace lockworm::study
