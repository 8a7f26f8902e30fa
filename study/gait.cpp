#include "study/gait.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "engine/backend.hpp"
#include "physics/model.hpp"
#include "physics/params.hpp"
#include "run/run.hpp"
#include "scene/scene.hpp"
#include "study/tradeoffs.hpp"
#include "study/study_files.hpp"

namespace lockworm::study {

namespace {

namespace fs = std::filesystem;

// Water (1 mPa s) to 30 Pa s, half a decade apart: Fang-Yen et al. 2010
// swam worms over about five decades of viscosity.
const std::vector<double> kDefaultViscosities = {1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0};

const std::vector<std::string> kColumns = {"medium",       "load_mpa_s",   "drag_normal_pa_s",        "drag_tangential_pa_s",
                                           "status",       "frequency_hz", "wavelength_body_lengths", "speed_mm_per_s",
                                           "wave_direction"};

// The viscosity of the liquid whose normal drag per unit length is c_n on
// this body (physics::slender_body_drag is linear in the viscosity).
double equivalent_viscosity(double drag_normal, const physics::BodyParams& body) {
  return drag_normal / physics::slender_body_drag(1.0, body.length, body.radius).normal;
}

// A published figure: a value or a range at a load, for one of the three
// quantities.
struct Published {
  const char* source;  // legend label
  double load_pa_s;
  double low, high;    // low == high: a single value
};
struct PublishedSet {
  std::vector<Published> frequency, wavelength, speed;
};

// ../shared/research/neuromechanics.md (beside the repository). Fang-Yen et al. 2010 (PNAS):
// swimming about 1.7-2 Hz and 1.5 body lengths, crawling on agar about
// 0.3-0.5 Hz and 0.65. Boyle, Berri & Cohen 2012, a run of their code
// (openworm/CelegansNeuromechanicalGaitModulation) as shipped: water 2.22 Hz,
// 1.63; their medium 0.1 (drag interpolated a tenth of the way from water to
// agar) 0.98 Hz, 0.89; agar 0.41 Hz, 0.66, 0.195 mm/s. Their drag totals
// (C_perp: water 5.2e-6, agar 128e-3 kg/s over the 1 mm body) are placed at
// the viscosity of equal normal drag, as the sweep's agar is.
PublishedSet published(const physics::BodyParams& body, double agar_load) {
  const auto bbc = [&](double c_perp_kg_s) { return equivalent_viscosity(c_perp_kg_s / 1e-3, body); };
  const double bbc_water = bbc(5.2e-6), bbc_agar = bbc(128e-3), bbc_medium = bbc(5.2e-6 + 0.1 * (128e-3 - 5.2e-6));
  const char* fy = "Fang-Yen et al. 2010 (worms)";
  const char* bbc_name = "Boyle, Berri & Cohen 2012 (model)";
  PublishedSet p;
  p.frequency = {{fy, 1e-3, 1.7, 2.0}, {fy, agar_load, 0.3, 0.5},
                 {bbc_name, bbc_water, 2.22, 2.22}, {bbc_name, bbc_medium, 0.98, 0.98}, {bbc_name, bbc_agar, 0.41, 0.41}};
  p.wavelength = {{fy, 1e-3, 1.5, 1.5}, {fy, agar_load, 0.65, 0.65},
                  {bbc_name, bbc_water, 1.63, 1.63}, {bbc_name, bbc_medium, 0.89, 0.89}, {bbc_name, bbc_agar, 0.66, 0.66}};
  p.speed = {{bbc_name, bbc_agar, 0.195, 0.195}};
  return p;
}

GaitPoint run_load(const GaitOptions& options, const std::string& medium_json, std::size_t index) {
  std::vector<std::string> settings = {"run.duration_s=" + nlohmann::json(options.duration).dump(),
                                       "solver.dt_s=" + nlohmann::json(options.physics_dt_s).dump()};
  if (!medium_json.empty()) settings.push_back("medium=" + medium_json);
  settings.push_back(trajectory_every_setting(options.scene, settings, 0.01));  // a frame every 10 ms
  const scene::Scene scene = scene::load_scene(options.scene, settings);
  GaitPoint g;
  g.medium = scene.resolved["medium"]["type"].get<std::string>();
  g.drag_normal_pa_s = scene.physics.drag_normal;
  g.drag_tangential_pa_s = scene.physics.drag_tangential;
  g.load_pa_s = g.medium == "liquid" ? scene.resolved["medium"]["viscosity_pa_s"].get<double>()
                                     : equivalent_viscosity(scene.physics.drag_normal, scene.physics.body);
  const fs::path out = fs::temp_directory_path() /
                       ("lockworm-gait-" + std::to_string(::getpid()) + "-" + std::to_string(index));
  fs::remove_all(out);
  run::RunOptions ro;
  ro.backend = options.backend;
  try {
    const run::RunSummary s = run::run_scene(scene, out, ro);
    g.frequency_hz = s.gait.frequency_hz;
    g.wavelength_body_lengths = s.gait.wavelength_body_lengths;
    g.speed_mm_per_s = 1e3 * s.gait.speed_m_per_s;
    g.wave_direction = s.gait.wave_direction;
  } catch (const physics::DivergenceError& e) {
    g.diverged = true;
    g.error = e.what();
  } catch (const engine::NeuralDivergenceError& e) {
    g.diverged = true;
    g.error = e.what();
  }
  fs::remove_all(out);
  fs::remove_all(fs::path(out.string() + ".partial"));
  return g;
}

void write_csv(const fs::path& file, const std::vector<GaitPoint>& points) {
  std::ofstream out = open_csv(file, kColumns);
  for (const GaitPoint& g : points) {
    out << g.medium << ',' << 1e3 * g.load_pa_s << ',' << g.drag_normal_pa_s << ',' << g.drag_tangential_pa_s << ','
        << (g.diverged ? "diverged" : "ok");
    if (g.diverged)
      out << ",,,,\n";
    else
      out << ',' << g.frequency_hz << ',' << g.wavelength_body_lengths << ',' << g.speed_mm_per_s << ','
          << g.wave_direction << '\n';
  }
  if (!out) throw StudyError("--csv: write failed: " + file.string());
}

// One panel of the plot: a quantity against log10 of the load (mPa s).
struct Panel {
  const char* title;
  const char* unit;
  double GaitPoint::*value;
  const std::vector<Published>* published;
};

void write_svg(const fs::path& file, const std::vector<GaitPoint>& points, const PublishedSet& pub,
               const std::string& caption) {
  const std::vector<Panel> panels = {{"frequency", "Hz", &GaitPoint::frequency_hz, &pub.frequency},
                                     {"wavelength", "body lengths", &GaitPoint::wavelength_body_lengths, &pub.wavelength},
                                     {"speed", "mm/s", &GaitPoint::speed_mm_per_s, &pub.speed}};
  const double W = 760, left = 80, right = 250, top = 50, panel_h = 190, gap = 50;
  const double H = top + panels.size() * (panel_h + gap) + 30;
  double lmin = 1e300, lmax = -1e300;
  for (const GaitPoint& g : points) lmin = std::min(lmin, g.load_pa_s), lmax = std::max(lmax, g.load_pa_s);
  const double xmin = std::floor(std::log10(1e3 * lmin)), xmax = std::max(xmin + 1, std::ceil(std::log10(1e3 * lmax)));
  const auto X = [&](double load_pa_s) { return left + (std::log10(1e3 * load_pa_s) - xmin) / (xmax - xmin) * (W - left - right); };
  std::ofstream o(file);
  if (!o) throw StudyError("--svg: cannot write " + file.string());
  o << std::setprecision(5);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << left << "\" y=\"22\" font-size=\"14\">Gait against load: one circuit, one parameter set</text>\n"
    << "<text x=\"" << left << "\" y=\"38\" fill=\"#555\">" << caption << "</text>\n";
  const char* model_colour = "#1f77b4";
  const auto published_colour = [](const Published& p) {
    return std::string(p.source).rfind("Fang-Yen", 0) == 0 ? "#d62728" : "#2ca02c";
  };
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const Panel& panel = panels[k];
    const double y0 = top + k * (panel_h + gap), y1 = y0 + panel_h;
    double vmax = 0.0;
    for (const GaitPoint& g : points)
      if (!g.diverged) vmax = std::max(vmax, g.*panel.value);
    for (const Published& p : *panel.published) vmax = std::max(vmax, p.high);
    vmax = vmax > 0.0 ? 1.15 * vmax : 1.0;
    const auto Y = [&](double v) { return y1 - std::max(0.0, v) / vmax * panel_h; };
    o << "<rect x=\"" << left << "\" y=\"" << y0 << "\" width=\"" << W - left - right << "\" height=\"" << panel_h
      << "\" fill=\"none\" stroke=\"#999\"/>\n";
    for (int e = static_cast<int>(xmin); e <= static_cast<int>(xmax); ++e) {
      const double x = X(std::pow(10.0, e) * 1e-3);
      o << "<line x1=\"" << x << "\" y1=\"" << y0 << "\" x2=\"" << x << "\" y2=\"" << y1 << "\" stroke=\"#eee\"/>"
        << "<text x=\"" << x << "\" y=\"" << y1 + 14 << "\" text-anchor=\"middle\">1e" << e << "</text>\n";
    }
    for (int t = 0; t <= 4; ++t) {
      const double v = vmax * t / 4.0, y = Y(v);
      o << "<text x=\"" << left - 6 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">" << std::setprecision(2) << v
        << std::setprecision(5) << "</text>\n";
    }
    o << "<text transform=\"translate(22," << (y0 + y1) / 2 << ") rotate(-90)\" text-anchor=\"middle\">" << panel.title
      << " (" << panel.unit << ")</text>\n";
    std::string path;
    for (const GaitPoint& g : points) {
      if (g.diverged) continue;
      std::ostringstream p;
      p << std::setprecision(5) << (path.empty() ? "M" : " L") << X(g.load_pa_s) << ' ' << Y(g.*panel.value);
      path += p.str();
    }
    if (!path.empty())
      o << "<path d=\"" << path << "\" fill=\"none\" stroke=\"" << model_colour << "\" stroke-width=\"1.5\"/>\n";
    for (const GaitPoint& g : points)
      if (!g.diverged)
        o << "<circle cx=\"" << X(g.load_pa_s) << "\" cy=\"" << Y(g.*panel.value) << "\" r=\"3.5\" fill=\""
          << model_colour << "\"/>\n";
    for (const Published& p : *panel.published) {
      const double x = X(p.load_pa_s) + 5;  // beside the model's point at the same load
      const std::string c = published_colour(p);
      if (p.high > p.low)
        o << "<line x1=\"" << x << "\" y1=\"" << Y(p.low) << "\" x2=\"" << x << "\" y2=\"" << Y(p.high)
          << "\" stroke=\"" << c << "\" stroke-width=\"3\"/>\n";
      else
        o << "<rect x=\"" << x - 3.5 << "\" y=\"" << Y(p.low) - 3.5 << "\" width=\"7\" height=\"7\" fill=\"none\" stroke=\""
          << c << "\" stroke-width=\"1.5\"/>\n";
    }
  }
  const double last = top + panels.size() * (panel_h + gap) - gap;
  o << "<text x=\"" << (left + W - right) / 2 << "\" y=\"" << last + 32
    << "\" text-anchor=\"middle\">load: viscosity (mPa s); agar at the viscosity of equal normal drag</text>\n";
  const double lx = W - right + 16;
  o << "<circle cx=\"" << lx << "\" cy=\"" << top + 10 << "\" r=\"3.5\" fill=\"" << model_colour << "\"/><text x=\""
    << lx + 10 << "\" y=\"" << top + 14 << "\">this model (last point: agar)</text>\n"
    << "<line x1=\"" << lx << "\" y1=\"" << top + 26 << "\" x2=\"" << lx << "\" y2=\"" << top + 38
    << "\" stroke=\"#d62728\" stroke-width=\"3\"/><rect x=\"" << lx - 3.5 << "\" y=\"" << top + 42
    << "\" width=\"7\" height=\"7\" fill=\"none\" stroke=\"#d62728\" stroke-width=\"1.5\"/><text x=\"" << lx + 10
    << "\" y=\"" << top + 40 << "\">Fang-Yen et al. 2010 (worms)</text>\n"
    << "<rect x=\"" << lx - 3.5 << "\" y=\"" << top + 58 << "\" width=\"7\" height=\"7\" fill=\"none\" stroke=\"#2ca02c\""
    << " stroke-width=\"1.5\"/><text x=\"" << lx + 10 << "\" y=\"" << top + 66
    << "\">Boyle, Berri &amp; Cohen 2012 (model)</text>\n</svg>\n";
  if (!o) throw StudyError("--svg: write failed: " + file.string());
}

}  // namespace

const std::vector<std::string>& gait_csv_columns() { return kColumns; }

std::vector<GaitPoint> run_gait_sweep(const GaitOptions& options) {
  require_positive_duration(options.duration);
  const scene::Scene base = load_neural_scene(options.scene, "the sweep");
  if (base.resolved["medium"]["type"] != "agar")
    throw StudyError("--scene: " + options.scene.string() + " is not on agar; the sweep's last load is the scene's agar");
  const std::vector<double>& viscosities = options.viscosities.empty() ? kDefaultViscosities : options.viscosities;
  for (double v : viscosities)
    if (!(v >= 1e-5 && v <= 100.0))
      throw StudyError("--viscosities: " + std::to_string(v) + " is not allowed; allowed: 1e-5..100 Pa s");
  require_output_folders({options.csv, options.svg});

  std::vector<GaitPoint> points;
  for (std::size_t i = 0; i <= viscosities.size(); ++i) {
    const std::string medium =
        i < viscosities.size()
            ? nlohmann::json{{"type", "liquid"}, {"viscosity_pa_s", viscosities[i]}}.dump()
            : std::string();  // the scene's own agar
    points.push_back(run_load(options, medium, i));
    if (options.on_progress) {
      const GaitPoint& g = points.back();
      std::ostringstream line;
      line << g.medium << ' ' << 1e3 * g.load_pa_s << " mPa s: "
           << (g.diverged ? "diverged: " + g.error
                          : std::to_string(g.frequency_hz) + " Hz, " + std::to_string(g.wavelength_body_lengths) +
                                " BL, " + std::to_string(g.speed_mm_per_s) + " mm/s");
      options.on_progress(line.str());
    }
  }
  write_csv(options.csv, points);
  std::ostringstream caption;
  caption << options.scene.filename().string() << ", " << options.backend << ", " << options.duration
          << " s per load; liquids: Gray &amp; Hancock drag from the viscosity";
  write_svg(options.svg, points, published(base.physics.body, points.back().load_pa_s), caption.str());
  return points;
}

}  // namespace lockworm::study
