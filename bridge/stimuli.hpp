// Timed mechanical stimuli a scene applies during a run, and the responses
// the summary measures. They are sensed, not pushed: the body feels no
// extra force (docs/scene.md). Chemical and thermal fields are in
// bridge/environment.hpp.
#pragma once

#include <optional>
#include <vector>

#include "bridge/environment.hpp"
#include "physics/gait.hpp"

namespace lockworm::bridge {

// force_uN on the body at `position` (0 = head, 1 = tail) from time_s for
// duration_s. Gentle touch: the anterior half is sensed by ALM/AVM, the
// posterior by PLM/PVM; harsh touch: by FLP and PVD; a tap on the plate
// shakes the whole body: every gentle touch neuron feels force_uN.
struct TouchStimulus {
  enum class Kind { gentle, harsh, tap };
  Kind kind = Kind::gentle;
  double time = 0.0;      // s
  double duration = 1.0;  // s
  double position = 0.1;  // body fraction (not used by a tap)
  double force_uN = 1.0;
};
const char* to_string(TouchStimulus::Kind kind);  // "touch", "harsh_touch", "tap" as in scene files

// Sum of the stimuli acting at time t, by what senses them.
neural::Mechanical touch_at(const std::vector<TouchStimulus>& touches, double t);

// Mean speed of the centroid along the body axis (tail -> head positive)
// over [from, to]: forward crawling is positive, reversing negative. 0 when
// the record holds fewer than two frames there.
double axial_speed(const std::vector<physics::MidlineFrame>& frames, double from, double to);

// Time from `onset` until the worm starts to move backward: the centroid's
// travel along the body axis (tail -> head positive) is accumulated from the
// onset; the reversal starts at its maximum, once it has fallen back from
// that maximum by `threshold_m` (body undulation alone does not). Empty when
// it never does within the record.
std::optional<double> reversal_latency(const std::vector<physics::MidlineFrame>& frames, double onset,
                                       double threshold_m = 20e-6);

}  // namespace lockworm::bridge
