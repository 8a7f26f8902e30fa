#include "study/habituation.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "run/run.hpp"
#include "scene/scene.hpp"
#include "study/study_files.hpp"
#include "study/tradeoffs.hpp"

namespace lockworm::study {

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kColumns = {"interval_s", "worm", "tap", "time_s", "reversal_mm"};

std::string number(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

void check(const HabituationOptions& o) {
  if (o.intervals_s.empty()) throw StudyError("--intervals: none given; allowed: one or more, in s");
  for (double i : o.intervals_s)
    if (!(i >= o.window_s) || !std::isfinite(i) || i > 3600.0)
      throw StudyError("--intervals: " + number(i) + " s is not allowed; allowed: " + number(o.window_s) +
                       " s (the window in which a reversal counts for its tap) to 3600 s");
  if (o.taps < 2 || o.taps > 100)
    throw StudyError("--taps: " + std::to_string(o.taps) + " is not allowed; allowed: 2..100");
  if (o.worms < 1 || o.worms > 1000)
    throw StudyError("--worms: " + std::to_string(o.worms) + " is not allowed; allowed: 1..1000");
  if (!(o.force_uN > 0.0) || o.force_uN > 10000.0)
    throw StudyError("--force: " + number(o.force_uN) + " uN is not allowed; allowed: > 0 to 10000 uN");
}

// Worm k of N starts its train k / N s after the first worm.
double first_tap(const HabituationOptions& o, int worm) {
  return o.first_tap_s + static_cast<double>(worm) / static_cast<double>(o.worms);
}

// One worm's train of taps: the reversal distance of each tap's response.
std::vector<double> run_train(const HabituationOptions& o, double interval, int worm) {
  const double first = first_tap(o, worm);
  nlohmann::json taps = nlohmann::json::array();
  for (int k = 0; k < o.taps; ++k)
    taps.push_back({{"type", "tap"}, {"time_s", first + k * interval}, {"force_uN", o.force_uN}});
  // The run ends a window after the last tap, so its response is whole.
  std::vector<std::string> settings = {"run.duration_s=" + number(first + (o.taps - 1) * interval + o.window_s),
                                       "stimuli=" + taps.dump()};
  settings.push_back(trajectory_every_setting(o.scene, settings, 0.1));  // the reversal scorer's frames
  const scene::Scene scene = scene::load_scene(o.scene, settings);
  const fs::path out = fs::temp_directory_path() /
                       ("lockworm-habituation-" + std::to_string(::getpid()) + "-" + std::to_string(worm));
  fs::remove_all(out);
  run::RunOptions ro;
  ro.backend = o.backend;
  run::run_scene(scene, out, ro);
  std::ifstream in(out / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  fs::remove_all(out);
  std::vector<double> response(static_cast<std::size_t>(o.taps), 0.0);
  for (const nlohmann::json& r : summary.at("behaviour").at("reversals")) {
    const double start = r.at("start_s").get<double>();
    for (int k = 0; k < o.taps; ++k) {
      const double t = first + k * interval;
      if (start >= t && start < t + o.window_s) response[static_cast<std::size_t>(k)] += r.at("distance_mm").get<double>();
    }
  }
  return response;
}

// Mean response against the tap's number, one polyline per interval.
void write_svg(const fs::path& file, const HabituationResult& r, const HabituationOptions& o) {
  std::ofstream out(file);
  if (!out) throw StudyError("--svg: cannot write " + file.string());
  const double w = 560, h = 360, left = 60, top = 40, right = 150, bottom = 50;
  double peak = 1e-9;
  for (const HabituationSeries& s : r.series)
    for (double m : s.mean_mm) peak = std::max(peak, m);
  const double y_max = std::ceil(peak * 20.0) / 20.0;  // mm, to the next 0.05
  const auto px = [&](int tap) { return left + (w - left - right) * (tap - 1) / std::max(1, o.taps - 1); };
  const auto py = [&](double mm) { return top + (h - top - bottom) * (1.0 - mm / y_max); };
  const char* colours[] = {"#c0392b", "#2471a3", "#229954", "#7d3c98", "#b9770e"};
  out << std::setprecision(5) << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h
      << "\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"" << left << "\" y=\"22\" font-size=\"14\">Tap habituation: mean reversal per tap, " << o.worms
      << " worms, " << o.force_uN << " uN</text>\n";
  out << "<line x1=\"" << left << "\" y1=\"" << py(0) << "\" x2=\"" << w - right << "\" y2=\"" << py(0)
      << "\" stroke=\"black\"/>\n<line x1=\"" << left << "\" y1=\"" << py(0) << "\" x2=\"" << left << "\" y2=\""
      << py(y_max) << "\" stroke=\"black\"/>\n";
  for (int k = 1; k <= o.taps; ++k)
    out << "<text x=\"" << px(k) << "\" y=\"" << py(0) + 16 << "\" text-anchor=\"middle\">" << k << "</text>\n";
  for (int k = 0; k <= 4; ++k)
    out << "<text x=\"" << left - 6 << "\" y=\"" << py(y_max * k / 4) + 4 << "\" text-anchor=\"end\">"
        << y_max * k / 4 << "</text>\n";
  out << "<text x=\"" << (left + w - right) / 2 << "\" y=\"" << h - 12 << "\" text-anchor=\"middle\">tap</text>\n"
      << "<text x=\"16\" y=\"" << (top + h - bottom) / 2 << "\" transform=\"rotate(-90 16 " << (top + h - bottom) / 2
      << ")\" text-anchor=\"middle\">reversal (mm)</text>\n";
  for (std::size_t i = 0; i < r.series.size(); ++i) {
    const HabituationSeries& s = r.series[i];
    const char* c = colours[i % 5];
    out << "<polyline fill=\"none\" stroke=\"" << c << "\" stroke-width=\"2\" points=\"";
    for (int k = 1; k <= o.taps; ++k) out << px(k) << ',' << py(s.mean_mm[static_cast<std::size_t>(k - 1)]) << ' ';
    out << "\"/>\n";
    const double ly = top + 16 * static_cast<double>(i);
    out << "<line x1=\"" << w - right + 12 << "\" y1=\"" << ly << "\" x2=\"" << w - right + 32 << "\" y2=\"" << ly
        << "\" stroke=\"" << c << "\" stroke-width=\"2\"/><text x=\"" << w - right + 36 << "\" y=\"" << ly + 4
        << "\">every " << s.interval_s << " s: " << std::setprecision(2) << 100.0 * s.retained << std::setprecision(5)
        << " % kept</text>\n";
  }
  out << "</svg>\n";
  if (!out) throw StudyError("--svg: write failed: " + file.string());
}

}  // namespace

const std::vector<std::string>& habituation_csv_columns() { return kColumns; }

HabituationResult run_habituation(const HabituationOptions& options) {
  check(options);
  load_neural_scene(options.scene, "the habituation assay");
  require_output_folders({options.csv, options.svg});
  HabituationResult r;
  for (double interval : options.intervals_s) {
    HabituationSeries s;
    s.interval_s = interval;
    for (int worm = 0; worm < options.worms; ++worm) {
      s.reversal_mm.push_back(run_train(options, interval, worm));
      if (options.on_progress) {
        std::ostringstream line;
        line << "every " << interval << " s, worm " << worm << ":";
        for (double d : s.reversal_mm.back()) line << ' ' << std::setprecision(3) << d;
        line << " mm";
        options.on_progress(line.str());
      }
    }
    s.mean_mm.assign(static_cast<std::size_t>(options.taps), 0.0);
    for (const std::vector<double>& train : s.reversal_mm)
      for (std::size_t k = 0; k < train.size(); ++k) s.mean_mm[k] += train[k] / options.worms;
    double later = 0.0;
    for (std::size_t k = 1; k < s.mean_mm.size(); ++k) later += s.mean_mm[k] / static_cast<double>(s.mean_mm.size() - 1);
    s.retained = s.mean_mm[0] > 0.0 ? later / s.mean_mm[0] : 0.0;
    r.series.push_back(std::move(s));
  }
  // Every run is done before a file is written: a failed run leaves no
  // half-written output.
  std::ofstream csv = open_csv(options.csv, kColumns);
  for (const HabituationSeries& s : r.series)
    for (int worm = 0; worm < options.worms; ++worm)
      for (int k = 0; k < options.taps; ++k) {
        csv << s.interval_s << ',' << worm << ',' << k + 1 << ',' << first_tap(options, worm) + k * s.interval_s << ','
            << s.reversal_mm[static_cast<std::size_t>(worm)][static_cast<std::size_t>(k)] << '\n';
      }
  if (!csv) throw StudyError("--csv: write failed: " + options.csv.string());
  write_svg(options.svg, r, options);
  return r;
}

}  // namespace lockworm::study
