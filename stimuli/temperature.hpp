// A linear temperature gradient on the plate and the temperature the worm
// was cultivated at (the one it seeks), a registered kind of
// stimuli/stimulus.hpp, sensed at the nose by AFD (Mori & Ohshima 1995). A
// scene has at most one.
#pragma once

#include "stimuli/stimulus.hpp"

namespace lockworm::stimuli {

class ThermalGradient final : public Stimulus {
 public:
  Eigen::Vector2d at = Eigen::Vector2d::Zero();
  double at_C = 20.0;  // temperature at `at`
  Eigen::Vector2d gradient_C_per_m = Eigen::Vector2d::Zero();
  double preferred_C = 20.0;
  double temperature_C(const Eigen::Vector2d& p) const { return at_C + gradient_C_per_m.dot(p - at); }

  std::string type() const override { return "temperature"; }
  void expose(const Sample& sample, Exposure& exposure) const override;
  std::vector<neural::Sense> senses() const override { return {neural::Sense::warmth}; }
  LogColumns log_columns() const override;
  // How much closer to the preferred temperature the nose ended.
  nlohmann::json response(const analysis::MidlineRecord& frames) const override;

  static std::shared_ptr<const Stimulus> read(scene::Reader& r);
};

}  // namespace lockworm::stimuli
