#include "study/chemotaxis.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "bridge/closed_loop.hpp"
#include "run/run.hpp"
#include "scene/scene.hpp"
#include "stimuli/chemical.hpp"
#include "study/study_files.hpp"
#include "study/tradeoffs.hpp"

namespace lockworm::study {

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kColumns = {"worm",          "heading_deg",           "score",
                                           "final_distance_mm", "final_control_distance_mm", "closest_distance_mm",
                                           "reached",       "reached_s"};

// Worm k's start heading: uniform on [0, 360) degrees, from the loop's
// counter-based normal sample of (seed, k) through the normal CDF, so each
// worm's heading depends on the seed and its index alone.
double start_heading_deg(std::uint64_t seed, int worm) {
  const double z = bridge::noise_sample(seed, static_cast<std::uint64_t>(worm), 0);
  return std::fmod(360.0 * 0.5 * std::erfc(-z / std::sqrt(2.0)), 360.0);
}

double distance(const double a[2], double x, double y) { return std::hypot(x - a[0], y - a[1]); }

// The nose (each midline's first point) over time, from the run's WCON.
void read_nose_track(const fs::path& wcon, ChemotaxisWorm& w) {
  std::ifstream in(wcon);
  const nlohmann::json doc = nlohmann::json::parse(in);
  const nlohmann::json& d = doc.at("data").at(0);
  const nlohmann::json &t = d.at("t"), &x = d.at("x"), &y = d.at("y");
  for (std::size_t i = 0; i < t.size(); ++i) {
    w.t.push_back(t[i].get<double>());
    w.x_mm.push_back(x[i].at(0).get<double>());
    w.y_mm.push_back(y[i].at(0).get<double>());
  }
}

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
  double lo[2] = {std::min({r.source_mm[0], r.control_mm[0], r.start_mm[0]}),
                  std::min({r.source_mm[1], r.control_mm[1], r.start_mm[1]})};
  double hi[2] = {std::max({r.source_mm[0], r.control_mm[0], r.start_mm[0]}),
                  std::max({r.source_mm[1], r.control_mm[1], r.start_mm[1]})};
  for (const ChemotaxisWorm& w : r.worms)
    for (std::size_t i = 0; i < w.t.size(); ++i) {
      lo[0] = std::min(lo[0], w.x_mm[i]), hi[0] = std::max(hi[0], w.x_mm[i]);
      lo[1] = std::min(lo[1], w.y_mm[i]), hi[1] = std::max(hi[1], w.y_mm[i]);
    }
  const double pad = o.score_radius_mm + 0.5;
  for (int a = 0; a < 2; ++a) lo[a] -= pad, hi[a] += pad;
  const double size = 560, margin = 40, span = std::max(hi[0] - lo[0], hi[1] - lo[1]);
  const double scale = size / span;
  const auto X = [&](double x) { return margin + (x - lo[0]) * scale; };
  const auto Y = [&](double y) { return margin + size - (y - lo[1]) * scale; };  // y up
  std::ofstream s(file);
  if (!s) throw StudyError("--svg: cannot write " + file.string());
  s << std::setprecision(5);
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << size + 2 * margin << "\" height=\""
    << size + 2 * margin + 40 << "\" font-family=\"sans-serif\" font-size=\"11\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << margin << "\" y=\"22\" font-size=\"14\">Chemotaxis plate: " << r.worms.size() << " worms, CI "
    << std::setprecision(3) << r.index << std::setprecision(5) << ", reached " << std::setprecision(3)
    << r.reached_fraction << std::setprecision(5) << "</text>\n";
  const auto circle = [&](const double c[2], double radius_mm, const char* colour, const char* label) {
    s << "<circle cx=\"" << X(c[0]) << "\" cy=\"" << Y(c[1]) << "\" r=\"" << radius_mm * scale << "\" fill=\"" << colour
      << "\" fill-opacity=\"0.15\" stroke=\"" << colour << "\"/>\n<text x=\"" << X(c[0]) << "\" y=\""
      << Y(c[1]) - radius_mm * scale - 4 << "\" text-anchor=\"middle\">" << label << "</text>\n";
  };
  circle(r.source_mm, o.score_radius_mm, r.repellent ? "#d62728" : "#2ca02c", r.repellent ? "repellent" : "attractant");
  circle(r.control_mm, o.score_radius_mm, "#7f7f7f", "control");
  for (const ChemotaxisWorm& w : r.worms) {
    if (w.t.empty()) continue;
    s << "<path d=\"";
    for (std::size_t i = 0; i < w.t.size(); ++i) s << (i == 0 ? "M" : " L") << X(w.x_mm[i]) << ' ' << Y(w.y_mm[i]);
    s << "\" fill=\"none\" stroke=\"#1f77b4\" stroke-opacity=\"0.7\"/>\n"
      << "<circle cx=\"" << X(w.x_mm.back()) << "\" cy=\"" << Y(w.y_mm.back()) << "\" r=\"2.5\" fill=\"#1f77b4\"/>\n";
  }
  s << "<circle cx=\"" << X(r.start_mm[0]) << "\" cy=\"" << Y(r.start_mm[1]) << "\" r=\"3\" fill=\"black\"/>\n"
    << "<text x=\"" << margin << "\" y=\"" << size + 2 * margin + 20 << "\">" << o.scene.filename().string() << ", "
    << o.backend << ", " << o.duration << " s per worm; tracks of the nose, dots at the end; circles: the scoring radius "
    << o.score_radius_mm << " mm</text>\n</svg>\n";
  if (!s) throw StudyError("--svg: write failed: " + file.string());
}

}  // namespace

const std::vector<std::string>& chemotaxis_csv_columns() { return kColumns; }

ChemotaxisResult run_chemotaxis(const ChemotaxisOptions& options) {
  require_positive_duration(options.duration);
  if (options.worms < 1 || options.worms > 10000)
    throw StudyError("--worms: " + std::to_string(options.worms) + " is not allowed; allowed: 1..10000");
  if (!(options.score_radius_mm > 0.0) || !(options.reach_mm > 0.0))
    throw StudyError("--radius and --reach must be positive (mm)");
  const scene::Scene base = load_neural_scene(options.scene, "the assay");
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
    w.index = k;
    w.heading_deg = start_heading_deg(options.seed, k);
    std::vector<std::string> settings = {"run.duration_s=" + nlohmann::json(options.duration).dump(),
                                         "worm.heading_deg=" + nlohmann::json(w.heading_deg).dump(),
                                         "run.seed=" + std::to_string((options.seed + static_cast<std::uint64_t>(k)) % 2147483647),
                                         "run.trajectory_every=100"};
    if (!options.ablate.empty()) settings.push_back("driver.ablate=" + nlohmann::json(options.ablate).dump());
    const scene::Scene scene = scene::load_scene(options.scene, settings);
    const fs::path out = fs::temp_directory_path() /
                         ("lockworm-chemotaxis-" + std::to_string(::getpid()) + "-" + std::to_string(k));
    fs::remove_all(out);
    run::RunOptions ro;
    ro.backend = options.backend;
    run::run_scene(scene, out, ro);
    read_nose_track(out / "trajectory.wcon", w);
    fs::remove_all(out);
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
