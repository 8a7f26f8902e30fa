#include "stimuli/chemical.hpp"

#include <algorithm>
#include <cmath>

namespace lockworm::stimuli {

double ChemicalSource::concentration_mM(const Eigen::Vector2d& p) const {
  const double r = (p - at).norm();
  if (profile == Profile::gaussian) return peak_mM * std::exp(-r * r / (2.0 * sigma_m * sigma_m));
  return peak_mM * std::min(1.0, radius_m / r);  // r = 0 gives radius / 0 = inf, min -> 1
}

void ChemicalSource::expose(const Sample& sample, Exposure& e) const {
  (repellent ? e.repellent_mM : e.attractant_mM) += concentration_mM(sample.nose);
}

std::vector<neural::Sense> ChemicalSource::senses() const {
  if (repellent) return {neural::Sense::repellent};
  return {neural::Sense::attractant_rise, neural::Sense::attractant_fall};
}

Stimulus::LogColumns ChemicalSource::log_columns() const { return {{}, {}, 1e3 * at.x(), 1e3 * at.y()}; }

nlohmann::json ChemicalSource::response(const analysis::MidlineRecord& frames) const {
  const Eigen::Vector2d first = frames.front().points.front(), last = frames.back().points.front();
  double closest = 1e300;
  frames.walk([&](const analysis::MidlineFrame& f) {
    closest = std::min(closest, (f.points.front() - at).norm());
    return true;
  });
  const double d0 = (first - at).norm(), d1 = (last - at).norm();
  return {{"type", "chemical"},
          {"kind", label()},
          {"initial_distance_mm", 1e3 * d0},
          {"final_distance_mm", 1e3 * d1},
          {"closest_distance_mm", 1e3 * closest},
          {"approach_mm", 1e3 * (d0 - d1)},
          {"initial_mM", concentration_mM(first)},
          {"final_mM", concentration_mM(last)}};
}

std::shared_ptr<const Stimulus> ChemicalSource::read(scene::Reader& s) {
  auto c = std::make_shared<ChemicalSource>();
  c->repellent = s.choice("kind", "attractant", {"attractant", "repellent"}) == "repellent";
  const auto xy = s.pair("at_mm", {0.0, 0.0}, 1e4, "[x, y] in mm, |x|, |y| <= 1e4");
  c->at = 1e-3 * Eigen::Vector2d(xy[0], xy[1]);
  c->peak_mM = s.number("peak_mM", c->peak_mM, 0.0, 1e4, "0..1e4 mM");
  const bool gaussian = s.choice("profile", "gaussian", {"gaussian", "diffusion"}) == "gaussian";
  c->profile = gaussian ? Profile::gaussian : Profile::diffusion;
  if (gaussian)
    c->sigma_m = 1e-3 * s.number("sigma_mm", 1e3 * c->sigma_m, 1e-3, 1e3, "1e-3..1e3 mm");
  else
    c->radius_m = 1e-3 * s.number("radius_mm", 1e3 * c->radius_m, 1e-3, 1e3, "1e-3..1e3 mm");
  return c;
}

}  // namespace lockworm::stimuli
