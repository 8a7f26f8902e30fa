// A point source of an attractant or a repellent on the plate, a registered
// kind of stimuli/stimulus.hpp. Sensed at the nose: the attractant by ASEL
// (ON) and ASER (OFF) through their adaptation (bridge/sensory_encoder.hpp),
// the repellent by ASH.
#pragma once

#include "stimuli/stimulus.hpp"

namespace lockworm::stimuli {

//  - gaussian:  C(r) = peak exp(-r^2 / (2 sigma^2)), the spread of a spot
//    left to diffuse (sigma^2 = 2 D t) as in a chemotaxis assay plate;
//  - diffusion: C(r) = peak min(1, radius / r), the steady state of a source
//    of that radius held at `peak` on a semi-infinite medium (C ~ 1/r).
class ChemicalSource final : public Stimulus {
 public:
  enum class Profile { gaussian, diffusion };
  bool repellent = false;
  Eigen::Vector2d at = Eigen::Vector2d::Zero();  // on the plate, m
  double peak_mM = 1.0;
  Profile profile = Profile::gaussian;
  double sigma_m = 2e-3;   // gaussian
  double radius_m = 2e-4;  // diffusion
  double concentration_mM(const Eigen::Vector2d& p) const;

  std::string type() const override { return "chemical"; }
  std::string label() const override { return repellent ? "repellent" : "attractant"; }
  void expose(const Sample& sample, Exposure& exposure) const override;
  std::vector<neural::Sense> senses() const override;
  LogColumns log_columns() const override;
  // The nose's distance to the source at the start, the end and closest.
  nlohmann::json response(const analysis::MidlineRecord& frames) const override;

  static std::shared_ptr<const Stimulus> read(scene::Reader& r);
};

}  // namespace lockworm::stimuli
