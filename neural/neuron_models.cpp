#include "neural/neuron_models.hpp"

namespace lockworm::neural {

const std::vector<NeuronModelKind>& neuron_models() {
  static const std::vector<NeuronModelKind> kinds = {
      {"graded", NeuronModel::graded, "leaky integrator with a sigmoid output (graded transmission)"},
      {"bistable", NeuronModel::bistable, "leaky integrator with a latch that switches on at on_mV and off at off_mV"},
  };
  return kinds;
}

std::vector<std::string> neuron_model_names() {
  std::vector<std::string> names;
  for (const NeuronModelKind& k : neuron_models()) names.emplace_back(k.name);
  return names;
}

std::optional<NeuronModel> neuron_model(std::string_view name) {
  for (const NeuronModelKind& k : neuron_models())
    if (name == k.name) return k.model;
  return std::nullopt;
}

const char* to_string(NeuronModel model) {
  for (const NeuronModelKind& k : neuron_models())
    if (k.model == model) return k.name;
  return "?";
}

}  // namespace lockworm::neural
