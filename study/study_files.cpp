#include "study/study_files.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "study/tradeoffs.hpp"

namespace lockworm::study {

scene::Scene load_neural_scene(const std::filesystem::path& file, const std::string& study) {
  if (!std::filesystem::is_regular_file(file))
    throw StudyError("--scene: " + file.string() + " is not a file (default: scenes/crawl-neural.json, "
                     "relative to the working folder)");
  scene::Scene s = scene::load_scene(file);
  if (!s.neural.enabled)
    throw StudyError("--scene: " + file.string() + " has driver.type sine; " + study + " needs a neural scene");
  return s;
}

void require_positive_duration(double seconds) {
  if (!(seconds > 0.0) || !std::isfinite(seconds)) {
    std::ostringstream what;
    what << "--duration: " << seconds << " is not allowed; allowed: > 0 s";
    throw StudyError(what.str());
  }
}

void require_output_folders(std::initializer_list<std::filesystem::path> outputs) {
  for (const std::filesystem::path& p : outputs) {
    const std::filesystem::path parent = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
    if (!std::filesystem::is_directory(parent))
      throw StudyError(p.string() + ": folder " + parent.string() + " does not exist");
  }
}

std::string trajectory_every_setting(const std::filesystem::path& scene, const std::vector<std::string>& settings,
                                     double seconds) {
  const double dt = scene::load_scene(scene, settings).physics.dt;
  return "run.trajectory_every=" + std::to_string(std::max<long long>(1, std::llround(seconds / dt)));
}

std::ofstream open_csv(const std::filesystem::path& file, const std::vector<std::string>& columns) {
  std::ofstream out(file);
  if (!out) throw StudyError("--csv: cannot write " + file.string());
  for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << '\n' << std::setprecision(6);
  return out;
}

}  // namespace lockworm::study
