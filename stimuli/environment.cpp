#include "stimuli/environment.hpp"

#include <algorithm>
#include <cmath>

namespace lockworm::stimuli {

double ChemicalSource::concentration_mM(const Eigen::Vector2d& p) const {
  const double r = (p - at).norm();
  if (profile == Profile::gaussian) return peak_mM * std::exp(-r * r / (2.0 * sigma_m * sigma_m));
  return peak_mM * std::min(1.0, radius_m / r);  // r = 0 gives radius / 0 = inf, min -> 1
}

namespace {

double sum(const std::vector<ChemicalSource>& sources, bool repellent, const Eigen::Vector2d& p) {
  double c = 0.0;
  for (const ChemicalSource& s : sources)
    if (s.repellent == repellent) c += s.concentration_mM(p);
  return c;
}

}  // namespace

double Environment::attractant_mM(const Eigen::Vector2d& p) const { return sum(sources, false, p); }
double Environment::repellent_mM(const Eigen::Vector2d& p) const { return sum(sources, true, p); }
bool Environment::has_attractant() const {
  return std::any_of(sources.begin(), sources.end(), [](const ChemicalSource& s) { return !s.repellent; });
}
bool Environment::has_repellent() const {
  return std::any_of(sources.begin(), sources.end(), [](const ChemicalSource& s) { return s.repellent; });
}

}  // namespace lockworm::stimuli
