#include "physics/sine_driver.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "physics/body.hpp"

namespace lockworm::physics {

VecX sine_theta(const SineDriverParams& p, double t) {
  VecX theta = VecX::Zero(anatomy::kMuscleCount);
  if (t < p.onset) return theta;
  constexpr double kN = 24.0;
  const double pi = std::numbers::pi;
  const double travel = p.forward ? -1.0 : 1.0;
  for (int m = 0; m < anatomy::kMuscleCount; ++m) {
    const int i = anatomy::muscle_number(m);
    const double s = p.amplitude * std::sin(2.0 * pi * (t - p.onset) / p.period + travel * 3.0 * pi * i / kN + p.phase);
    const Quadrant q = anatomy::muscle_quadrant(m);
    const bool positive_side = p.plane == BendPlane::left_right ? (q == Quadrant::dl || q == Quadrant::vl)
                                                                : (q == Quadrant::dl || q == Quadrant::dr);
    theta[m] = std::max(0.0, positive_side ? s : -s);
  }
  return theta;
}

}  // namespace lockworm::physics
