#include "stimuli/touch.hpp"

namespace lockworm::stimuli {

const char* to_string(TouchStimulus::Kind kind) {
  switch (kind) {
    case TouchStimulus::Kind::gentle: return "touch";
    case TouchStimulus::Kind::harsh: return "harsh_touch";
    case TouchStimulus::Kind::tap: return "tap";
  }
  return "?";
}

stimuli::Mechanical touch_at(const std::vector<TouchStimulus>& touches, double t) {
  stimuli::Mechanical m;
  for (const TouchStimulus& s : touches) {
    if (t < s.time || t >= s.time + s.duration) continue;
    const bool anterior = s.position < 0.5;
    switch (s.kind) {
      case TouchStimulus::Kind::gentle: (anterior ? m.gentle_anterior_uN : m.gentle_posterior_uN) += s.force_uN; break;
      case TouchStimulus::Kind::harsh: (anterior ? m.harsh_anterior_uN : m.harsh_posterior_uN) += s.force_uN; break;
      case TouchStimulus::Kind::tap:
        m.gentle_anterior_uN += s.force_uN;
        m.gentle_posterior_uN += s.force_uN;
        break;
    }
  }
  return m;
}

}  // namespace lockworm::stimuli
