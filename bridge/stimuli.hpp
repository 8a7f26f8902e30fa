// Stimuli a scene applies during a run, and the responses the summary
// measures. Only gentle touch has a path into the circuits so far; it is
// sensed, not pushed: the body feels no extra force (docs/scene.md).
#pragma once

#include <optional>
#include <vector>

#include "physics/gait.hpp"

namespace lockworm::bridge {

// Gentle touch: force_uN on the body at `position` (0 = head, 1 = tail)
// from time_s for duration_s. The anterior half is sensed by ALM/AVM, the
// posterior half by PLM.
struct TouchStimulus {
  double time = 0.0;      // s
  double duration = 1.0;  // s
  double position = 0.1;  // body fraction
  double force_uN = 1.0;
};

struct TouchForce {
  double anterior_uN = 0.0;
  double posterior_uN = 0.0;
};

// Sum of the touches acting at time t, by half of the body.
TouchForce touch_at(const std::vector<TouchStimulus>& touches, double t);

// Time from `onset` until the worm starts to move backward: the centroid's
// travel along the body axis (tail -> head positive) is accumulated from the
// onset; the reversal starts at its maximum, once it has fallen back from
// that maximum by `threshold_m` (body undulation alone does not). Empty when
// it never does within the record.
std::optional<double> reversal_latency(const std::vector<physics::MidlineFrame>& frames, double onset,
                                       double threshold_m = 20e-6);

}  // namespace lockworm::bridge
