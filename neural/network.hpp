// A neural network in physical units (what a circuit or the connectome
// describes) and its compilation into the fixed-point image the engine
// loads. The engine integrates, per neuron i with forward Euler at step dt,
//   C dV/dt = -gL (V - EL) + sum_chem g s(Vpre) (E_class - V)
//             + sum_gap g (Vj - V) + I_ext,
// so the compiler turns every conductance g into the per-step gain dt*g/C of
// the neuron it acts on, and every current into the drive I/gL in mV.
#pragma once

#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "hls/lw_engine.hpp"

namespace lockworm::neural {

enum class NeuronModel { graded, bistable };
enum class SynapseClass { excitatory, inhibitory };

struct Neuron {
  std::string name;
  NeuronModel model = NeuronModel::graded;
  double capacitance_pF = 1.0;
  double leak_nS = 0.1;
  double rest_mV = -35.0;
  double on_mV = -20.0;   // bistable: switches on at V >= on
  double off_mV = -30.0;  // bistable: switches off at V <= off
  bool initially_on = false;  // bistable: the latch at t = 0 (breaks left/right symmetry)
  double initial_mV = std::numeric_limits<double>::quiet_NaN();  // V at t = 0; NaN: rest_mV
};

struct ChemicalSynapse {
  int pre = 0;
  int post = 0;
  SynapseClass cls = SynapseClass::excitatory;
  double conductance_nS = 0.0;
};

// Symmetric: one record per pair, acting on both neurons.
struct GapJunction {
  int a = 0;
  int b = 0;
  double conductance_nS = 0.0;
};

// Drive of one muscle per unit of neuron output (dimensionless; negative for
// inhibitory junctions, which lower theta).
struct NeuromuscularJunction {
  int neuron = 0;
  int muscle = 0;  // index in anatomy::muscle_names() order
  double weight = 0.0;
};

struct Network {
  std::vector<Neuron> neurons;
  std::vector<ChemicalSynapse> chemical;
  std::vector<GapJunction> gap;
  std::vector<NeuromuscularJunction> muscle;
  int muscle_count = 95;
  double excitatory_reversal_mV = 0.0;
  double inhibitory_reversal_mV = -70.0;
  double sigmoid_half_mV = -35.0;   // graded output s(V) = 1 / (1 + exp(-(V - half) / slope))
  double sigmoid_slope_mV = 8.0;
  double muscle_tau_s = 0.1;        // theta low-pass time constant
  double theta_max = 1.0;           // upper clamp of theta (K format)

  int find(const std::string& name) const;  // -1 when absent
};

// Thrown with a message that names the neuron, synapse or field and the
// allowed range when a network cannot be represented in the engine's formats.
struct NetworkError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The engine image for neural step `dt_s` at the engine's formats, with every
// neuron at rest. A gain or potential outside its format is an error; a gain
// that rounds to zero at few fraction bits is not (that is the accuracy the
// formats trade away).
struct CompiledNetwork {
  std::unique_ptr<hls::EngineConfig> config;
  std::unique_ptr<hls::EngineState> state;
  int saturating_targets = 0;  // neurons whose summed per-step gains exceed K (their sums saturate)
  hls::Formats formats;
};
// NetworkError naming the neuron, synapse or field when the network is not
// physically meaningful at step dt_s: bad indices, non-positive dt,
// capacitance, tau or sigmoid slope, negative conductances, theta_max < 0,
// off >= on for a bistable neuron, non-finite values. Every backend checks
// this; compile() also checks what the fixed formats can hold, which the
// float reference deliberately does not (it is used to study the engine near
// and past its formats' limits).
void validate(const Network& network, double dt_s);

CompiledNetwork compile(const Network& network, double dt_s, const hls::Formats& formats = hls::kDefaultFormats);

// Conversions between physical values and the engine's formats (round to
// nearest, saturating).
int32_t to_v(double mV, const hls::Formats& formats = hls::kDefaultFormats);
int32_t to_k(double value, const hls::Formats& formats = hls::kDefaultFormats);
double from_v(int32_t v, const hls::Formats& formats = hls::kDefaultFormats);
double from_k(int32_t k, const hls::Formats& formats = hls::kDefaultFormats);

}  // namespace lockworm::neural
