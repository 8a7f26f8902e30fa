// The circuits a scene can run on a neural backend, with what the bridge
// needs to know about them besides the network: which neurons sense body
// stretch (and where), which sense touch, and which carry the command drive.
//  - motor-circuit: written by the project from Boyle, Berri & Cohen 2012
//    (Front. Comput. Neurosci. 6:10): units along the body, each with a
//    dorsal and a ventral B-type (forward) and A-type (backward) bistable
//    motor neuron that excites its side's muscles and, through a D-type
//    GABAergic neuron, relaxes the opposite side; B-type neurons sense the
//    stretch of their own side over a field posterior to them, A-type over a
//    field anterior to them; AVB drives the B-type neurons, AVA the A-type,
//    through gap junctions.
//  - connectome: the full somatic nervous system (bridge/connectome.hpp),
//    its DB/VB/DA/VA neurons bistable and proprioceptive as in the motor circuit,
//    touch on ALM/AVM/PLM.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "bridge/network.hpp"

namespace lockworm::neural {

struct Proprioceptor {
  int neuron = 0;
  bool ventral = false;   // senses the ventral (else dorsal) muscles' stretch
  double from = 0.0;      // receptive field along the body, 0 = head, 1 = tail
  double to = 0.0;
};

enum class TouchRegion { anterior, posterior };
struct TouchSensor {
  int neuron = 0;
  TouchRegion region = TouchRegion::anterior;
};

struct Circuit {
  std::string name;
  Network network;
  std::vector<Proprioceptor> proprioceptors;
  std::vector<TouchSensor> touch;
  std::vector<int> forward_command;   // AVB
  std::vector<int> backward_command;  // AVA
};

struct MotorCircuitOptions {
  int units = 12;                   // BBC 2012 use 12 units
  double field_body_lengths = 0.1;  // length of each receptive field
};
Circuit motor_circuit(const MotorCircuitOptions& options = {});

Circuit connectome_circuit(const std::filesystem::path& dir);

}  // namespace lockworm::neural
