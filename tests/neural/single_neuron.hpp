// A network of one graded neuron and no muscles: the base of the analytic
// dynamics tests of every backend.
#pragma once

#include "neural/network.hpp"

namespace lockworm::test {

inline neural::Network single_neuron(double c_pF, double g_nS, double rest_mV) {
  neural::Network net;
  net.muscle_count = 0;
  net.neurons.push_back({"A", neural::NeuronModel::graded, c_pF, g_nS, rest_mV});
  return net;
}

}  // namespace lockworm::test
