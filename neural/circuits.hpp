// The circuits a scene can run on a neural backend, with what the bridge
// needs to know about them besides the network: which neurons sense body
// stretch (and where), which sense touch, and which carry the command drive.
//  - motor-circuit: written by the project from published descriptions,
//    real neuron classes only (AVB and AVA lump their L/R pairs; DB_u3 is
//    unit 3's copy of the DB class). Units along the body (Boyle, Berri &
//    Cohen 2012, Front. Comput. Neurosci. 6:10), each with a dorsal and a
//    ventral B-type (forward) and A-type (backward) bistable motor neuron
//    that excites its side's muscles, and D-type GABAergic neurons that
//    relax the opposite side. AVB brings the B-type neurons, AVA the
//    A-type, into their bistable band through gap junctions. There is no
//    oscillator: the rhythm is the proprioceptive reflex loop of BBC 2012
//    (Wen et al. 2012, Neuron 76:750: B-type neurons sense the bend). A
//    B-type neuron is excited by its own side's stretch over a field from
//    its unit towards the tail, so its own contraction switches it off and
//    the opposite side takes over; an A-type neuron likewise over a field
//    towards the head. Its period is the time the body takes to bend
//    through the latch's hysteresis band, so it follows the load: the gait
//    adapts to the medium (docs/locomotion.md has the parameters, their
//    sources and the measured gaits).
//    Gentle touch: ALM/AVM (anterior) excite AVA and inhibit AVB, PLM
//    (posterior) the reverse (Chalfie et al. 1985's touch circuit, without
//    its AVD/PVC relays), so a touch to the head reverses a forward crawl.
//    PVM senses the posterior too but barely drives the response (Chalfie &
//    Sulston 1981), so a tap, felt by all of them, reverses the worm as in
//    Rankin's tap assays. Harsh touch: FLP (head) towards AVA, PVD
//    (posterior) towards AVB (Way & Chalfie 1989; Chatzigeorgiou & Schafer
//    2011). Chemosensation, one synapse from sensor to command where the
//    worm has two or three: ASEL (ON) towards AVB as through AIY, ASER (OFF)
//    towards AVA as through AIB, the pirouette strategy of Pierce-Shimomura
//    et al. 1999 and the ON/OFF pair of Suzuki et al. 2008; ASH (repellent)
//    towards AVA (Hilliard et al. 2005). Temperature: AFD towards AVA when
//    the nose moves away from the preferred temperature (warming above it,
//    cooling below it: Mori & Ohshima 1995's thermotaxis, with AFD's
//    adapting response to temperature change, Clark et al. 2006).
//  - connectome: the full somatic nervous system (neural/connectome.hpp),
//    its DB/VB/DA/VA neurons bistable and proprioceptive by the same rule,
//    the senses on the table's own neurons (ALM/AVM, PLM/PVM, FLP, PVD,
//    ASEL, ASER, ASH, AFD; AWA with ASEL, AWC with ASER). It has no
//    oscillator added: whatever rhythm it shows is its own.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "neural/network.hpp"

namespace lockworm::neural {

struct Proprioceptor {
  int neuron = 0;
  bool ventral = false;   // senses the ventral (else dorsal) muscles' stretch
  double from = 0.0;      // receptive field along the body, 0 = head, 1 = tail
  double to = 0.0;
  // mV of drive per unit of differential strain; unset: the scene's
  // driver.stretch_gain_mV. Lets one class of receptors (the A-type, say)
  // keep its gain while another's is changed.
  std::optional<double> gain_mV;
};

// What a sensory neuron responds to. The encoder turns each into drive
// (bridge/closed_loop.hpp, docs/bridge.md).
enum class Sense {
  gentle_touch_anterior,   // ALM, AVM: gentle touch (and tap) on the anterior half
  gentle_touch_posterior,  // PLM, PVM: on the posterior half
  harsh_touch_anterior,    // FLP: harsh touch to the head and anterior body
  harsh_touch_posterior,   // PVD: harsh touch to the posterior body
  attractant_rise,         // ASEL (ON cell): attractant at the nose rising above its adapted level
  attractant_fall,         // ASER (OFF cell): falling below it
  repellent,               // ASH: repellent at the nose
  warmth,                  // AFD: the nose warming while above the preferred temperature (or cooling below it)
};
inline constexpr int kSenseCount = 8;
const char* to_string(Sense sense);
// The sense's name in network files (the enumerator's name), and back.
const char* sense_key(Sense sense);
std::optional<Sense> sense_from_key(std::string_view key);
std::vector<std::string> sense_keys();

// How strongly each sense drives its neurons (the scene's driver.senses),
// with the defaults in one place for the scene and the sensory encoder.
struct SenseGains {
  double touch_mV_per_uN = 20.0;        // gentle touch and tap
  double harsh_touch_mV_per_uN = 1.0;   // harsh touch is ~100 uN (a wire pick), gentle ~1 uN (a hair)
  double attractant_mV_per_mM = 200.0;  // on the change from the adapted level
  double repellent_mV_per_mM = 100.0;
  double warmth_mV_per_K = 200.0;       // on the change from the adapted temperature
  // ASE's and AFD's adapted levels follow the concentration and the
  // temperature with this lag, so they signal the change over about tau.
  double adaptation_tau_s = 1.0;
  // Habituation of the gentle touch neurons (ALM, AVM; PLM, PVM): every
  // touch, as it ends, leaves their response to the next one smaller by this
  // fraction, and the response recovers towards full with
  // touch_recovery_tau_s. Repeated taps then habituate, faster at short
  // intervals than at long ones (Rankin et al. 1990); tuned
  // (docs/navigation.md).
  double touch_habituation = 0.2;
  double touch_recovery_tau_s = 60.0;
};

struct SensoryNeuron {
  int neuron = 0;
  Sense sense = Sense::gentle_touch_anterior;
};

struct Circuit {
  std::string name;
  Network network;
  std::vector<Proprioceptor> proprioceptors;
  std::vector<SensoryNeuron> sensors;
  std::vector<int> forward_command;   // AVB
  std::vector<int> backward_command;  // AVA
};

struct MotorCircuitOptions {
  int units = 12;                   // BBC 2012 use 12 units
  // Each receptive field, from the unit towards the tail (B) or the head
  // (A). Tuned: BBC use 6 of 12 units; 4 of 12 gives the swimming
  // wavelength (docs/locomotion.md has the range).
  double field_body_lengths = 1.0 / 3.0;
  // Low-pass of muscle activation (BBC's T_muscle): how long a bend takes
  // to build.
  double muscle_tau_s = 0.1;
  // The commands' gap junctions onto the dorsal neurons; the ventral ones
  // are stronger in the ratio of c302's contact counts (circuits.cpp).
  double command_gap_nS = 0.04;
  double command_gap_a_nS = 0.035;  // tuned with command_chem_a_nS
  double vd_inhibition_nS = 0.2;  // VD -> VB, VA
  double command_pF = 50.0;       // AVB, AVA
  // AVA's chemical synapses on DA and VA (83 and 84 in c302's table).
  // Tuned with command_gap_a_nS: a touch, which brings AVA only to about
  // -6 mV through AVD, must switch the backward rhythm on, and the command
  // drive (AVA near +12 mV) must still crawl backwards.
  double command_chem_a_nS = 0.02;
  // Anterior touch and tap: ALM/AVM -> AVD -> AVA (circuits.cpp). Tuned:
  // AVD's membrane time constant (at most 1.5 s: the fixed-point engine
  // stalls a slower one above rest), the ALM/AVM -> AVD conductance
  // relative to their old ones onto AVA (AVD charges over about the 0.2 s
  // of a tap, so a stronger tap holds the reversal longer), and AVD -> AVA.
  double avd_tau_s = 1.5;
  double avd_input_scale = 0.03;
  double avd_ava_nS = 30.0;
  // RIM, AVA's gap-junction partner, inhibits AVB (tyramine, LGC-55). Tuned:
  // a light RIM on a weak gap junction follows AVA without loading it (at
  // 1 nS the backward command stops crawling).
  double rim_pF = 1.0;
  double ava_rim_gap_nS = 0.3;
  double rim_avb_nS = 10.0;
};
Circuit motor_circuit(const MotorCircuitOptions& options = {});

Circuit connectome_circuit(const std::filesystem::path& dir);

// The roles a network of the worm's own neurons gets by their names (the
// connectome's, and a NeuroML2 import's): the sensory neurons above with
// their senses, AVBL/AVBR the forward and AVAL/AVAR the backward command.
// Names the network lacks are skipped.
void assign_named_roles(Circuit& circuit);

// Laser ablation: removes the named neurons, each given by its name or its
// class (the name without a trailing side/number: "AVB" for AVBL and AVBR,
// "DB" for DB01..DB07 or DB_u1..DB_u12), with every synapse, gap junction,
// neuromuscular junction, sensor and command role they had. Returns the
// removed neurons' names; throws NetworkError naming the first entry that
// matches no neuron.
std::vector<std::string> ablate(Circuit& circuit, const std::vector<std::string>& names);

// A scene's change to the neurons a name or class (as for ablate) selects:
// each field that is set replaces the circuit's value.
struct NeuronOverride {
  std::string neurons;  // a name or a class
  std::optional<NeuronModel> model;
  std::optional<double> capacitance_pF, leak_nS, rest_mV, on_mV, off_mV;
};
// Applies the overrides in order (a later one wins where both select a
// neuron). Throws NetworkError naming an entry that selects no neuron.
void override_neurons(Circuit& circuit, const std::vector<NeuronOverride>& overrides);

}  // namespace lockworm::neural
