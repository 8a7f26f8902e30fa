// The seed's neuron-free muscle driver (seed eq. 7):
//   theta_i(t) = C sin(2 pi t / T - 3 pi i / N + phi0),  N = 24,
// i the muscle number along the body (1 = head). One side of the bending
// plane gets this signal, the other its negative; muscles only pull, so a
// negative value means a relaxed muscle (theta = 0). Forward crawling is the
// wave running head to tail; backward flips the sign of the spatial term.
#pragma once

#include "physics/types.hpp"

namespace lockworm::physics {

enum class BendPlane {
  left_right,      // the seed: left muscles (MDL, MVL) against right (MDR, MVR)
  dorsal_ventral,  // a real worm: dorsal (MDL, MDR) against ventral (MVL, MVR)
};

struct SineDriverParams {
  double amplitude = 2000.0;  // C (seed value)
  double period = 2.0;        // T, s
  double phase = 0.0;         // phi0, rad
  bool forward = true;
  BendPlane plane = BendPlane::left_right;
  // Driver time starts at onset; before it every muscle is relaxed.
  double onset = 0.0;         // s
};

// theta for the 95 muscles (kMuscleCount, named order of body.hpp) at time t.
VecX sine_theta(const SineDriverParams& p, double t);

}  // namespace lockworm::physics
