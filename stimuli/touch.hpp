// Timed mechanical stimuli a scene applies during a run. They are sensed,
// not pushed: the body feels no extra force (docs/scene.md). Chemical and
// thermal fields are in stimuli/environment.hpp.
#pragma once

#include <vector>

#include "stimuli/environment.hpp"

namespace lockworm::stimuli {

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
stimuli::Mechanical touch_at(const std::vector<TouchStimulus>& touches, double t);

}  // namespace lockworm::stimuli
