// Every stimulus kind a scene can name, by its "type": the one list to
// extend when a kind is added (docs/architecture.md).
#include <algorithm>

#include "stimuli/chemical.hpp"
#include "stimuli/stimulus.hpp"
#include "stimuli/temperature.hpp"
#include "stimuli/touch.hpp"
#include "stimuli/vibration.hpp"

namespace lockworm::stimuli {

const std::vector<StimulusKind>& stimulus_kinds() {
  static const std::vector<StimulusKind> kinds = {
      {"touch", [](scene::Reader& r) { return TouchStimulus::read(r, TouchStimulus::Kind::gentle); }},
      {"harsh_touch", [](scene::Reader& r) { return TouchStimulus::read(r, TouchStimulus::Kind::harsh); }},
      {"tap", [](scene::Reader& r) { return TouchStimulus::read(r, TouchStimulus::Kind::tap); }},
      {"chemical", ChemicalSource::read},
      {"temperature", ThermalGradient::read},
      {"vibration", PlateVibration::read},
  };
  return kinds;
}

std::shared_ptr<const Stimulus> read_stimulus(scene::Reader& element) {
  std::vector<std::string> types;
  for (const StimulusKind& k : stimulus_kinds()) types.emplace_back(k.type);
  const std::string type = element.choice("type", "touch", types);
  const auto kind = std::find_if(stimulus_kinds().begin(), stimulus_kinds().end(),
                                 [&](const StimulusKind& k) { return type == k.type; });
  return kind->read(element);
}

Exposure exposure(const StimulusList& stimuli, const Sample& sample) {
  Exposure e;
  for (const auto& s : stimuli) s->expose(sample, e);
  return e;
}

bool active(const Stimulus& stimulus, double t) {
  const auto w = stimulus.window();
  return !w || (t >= w->first && t < w->second);
}

}  // namespace lockworm::stimuli
