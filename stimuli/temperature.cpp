#include "stimuli/temperature.hpp"

#include <cmath>

namespace lockworm::stimuli {

void ThermalGradient::expose(const Sample& sample, Exposure& e) const {
  e.temperature_C = temperature_C(sample.nose);
  e.preferred_C = preferred_C;
}

Stimulus::LogColumns ThermalGradient::log_columns() const { return {{}, {}, 1e3 * at.x(), 1e3 * at.y()}; }

nlohmann::json ThermalGradient::response(const analysis::MidlineRecord& frames) const {
  const double t0 = temperature_C(frames.front().points.front()), t1 = temperature_C(frames.back().points.front());
  return {{"type", "temperature"},
          {"preferred_C", preferred_C},
          {"initial_C", t0},
          {"final_C", t1},
          {"approach_K", std::abs(t0 - preferred_C) - std::abs(t1 - preferred_C)}};
}

std::shared_ptr<const Stimulus> ThermalGradient::read(scene::Reader& s) {
  auto t = std::make_shared<ThermalGradient>();
  const auto xy = s.pair("at_mm", {0.0, 0.0}, 1e4, "[x, y] in mm, |x|, |y| <= 1e4");
  t->at = 1e-3 * Eigen::Vector2d(xy[0], xy[1]);
  t->at_C = s.number("at_C", t->at_C, -20.0, 60.0, "-20..60 degrees C");
  const auto g = s.pair("gradient_C_per_mm", {0.0, 0.0}, 100.0, "[gx, gy] in degrees C per mm, each within +-100");
  t->gradient_C_per_m = 1e3 * Eigen::Vector2d(g[0], g[1]);
  t->preferred_C =
      s.number("preferred_C", t->preferred_C, -20.0, 60.0, "-20..60 degrees C (the cultivation temperature)");
  return t;
}

}  // namespace lockworm::stimuli
