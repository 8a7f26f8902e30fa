// What acts on the worm's senses from outside: the plate's chemical and
// thermal landscape, as the worm's nose samples it, and mechanical stimuli.
// Positions are on the plate (x, y in m); the sensory encoder reads these at
// the head's ring centre every neural step (bridge/closed_loop.hpp).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace lockworm::stimuli {

// A point source of an attractant or a repellent.
//  - gaussian:  C(r) = peak exp(-r^2 / (2 sigma^2)), the spread of a spot
//    left to diffuse (sigma^2 = 2 D t) as in a chemotaxis assay plate;
//  - diffusion: C(r) = peak min(1, radius / r), the steady state of a source
//    of that radius held at `peak` on a semi-infinite medium (C ~ 1/r).
struct ChemicalSource {
  enum class Profile { gaussian, diffusion };
  bool repellent = false;
  Eigen::Vector2d at = Eigen::Vector2d::Zero();
  double peak_mM = 1.0;
  Profile profile = Profile::gaussian;
  double sigma_m = 2e-3;   // gaussian
  double radius_m = 2e-4;  // diffusion
  double concentration_mM(const Eigen::Vector2d& p) const;
};

// A linear temperature gradient and the temperature the worm was
// cultivated at (the one it seeks).
struct ThermalGradient {
  Eigen::Vector2d at = Eigen::Vector2d::Zero();
  double at_C = 20.0;  // temperature at `at`
  Eigen::Vector2d gradient_C_per_m = Eigen::Vector2d::Zero();
  double preferred_C = 20.0;
  double temperature_C(const Eigen::Vector2d& p) const { return at_C + gradient_C_per_m.dot(p - at); }
};

// Mechanical stimuli acting at a moment, by what senses them.
struct Mechanical {
  double gentle_anterior_uN = 0.0;  // ALM, AVM
  double gentle_posterior_uN = 0.0; // PLM, PVM
  double harsh_anterior_uN = 0.0;   // FLP
  double harsh_posterior_uN = 0.0;  // PVD
  bool operator==(const Mechanical&) const = default;
};

struct Environment {
  std::vector<ChemicalSource> sources;
  std::optional<ThermalGradient> thermal;
  // Sums over the sources of each kind.
  double attractant_mM(const Eigen::Vector2d& p) const;
  double repellent_mM(const Eigen::Vector2d& p) const;
  bool has_attractant() const;
  bool has_repellent() const;
};

}  // namespace lockworm::stimuli
