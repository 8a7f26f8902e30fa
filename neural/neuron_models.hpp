// The engine's neuron models by the names scene and network files use: one
// entry each (the equations are in docs/neural-engine.md, implemented in
// hls/lw_engine.cpp, rtl/lw_engine.sv and engine/float_backend.cpp).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "neural/network.hpp"

namespace lockworm::neural {

struct NeuronModelKind {
  const char* name;
  NeuronModel model;
  const char* what;  // one line for messages and docs
};
const std::vector<NeuronModelKind>& neuron_models();
std::vector<std::string> neuron_model_names();
std::optional<NeuronModel> neuron_model(std::string_view name);
const char* to_string(NeuronModel model);

}  // namespace lockworm::neural
