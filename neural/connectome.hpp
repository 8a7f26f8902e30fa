// The published hermaphrodite connectome (the tables described in the
// connectome folder's README) as a neural::Network. What is taken from where
// is a scientific choice, so here it is in full:
//
// Neurons: every somatic neuron of neurons.csv (system == somatic: 282,
//   including CANL, CANR and VC6, which have no synapses), in the file's row
//   order. The 20 pharyngeal neurons are left out: the pharynx is a separate
//   nervous system, joined to the somatic one only through RIPL/RIPR, and it
//   drives no body-wall muscle. Every neuron is a copy of
//   ConnectomeOptions::neuron_defaults with its name filled in.
//
// Chemical synapses: the `chemical` rows of varshney2011_neuron_neuron.csv
//   (S + Sp per ordered pair: 2194 edges, 6394 synapses, the counts published
//   by Varshney et al. 2011; the c302 table drops 105 duplicated S/Sp values,
//   see the README). Conductance = synapses x synapse_nS.
//   Sign, the c302 rule: the same (pre, post) `chemical` row of
//   c302_neuron_neuron.csv gives the transmitter; any value containing "GABA"
//   makes the synapse inhibitory, every other value (including none)
//   excitatory. Pairs missing from c302 use the presynaptic neuron's
//   transmitter in neurons.csv instead (counted in the report). Note that
//   c302 labels some cells GABAergic that neurons.csv (owmeta) does not
//   (DVA, DVC, RIA, RID, RIV, BDU), and the labels are dated (README).
//
// Gap junctions: the `electrical` rows of varshney2011_neuron_neuron.csv,
//   one GapJunction per unordered pair {a, b} with a < b (network indices),
//   sorted by (a, b). The tables list most pairs in both directions; the
//   count is the larger of the two when they differ, or the one given when
//   only one direction is listed (both counted in the report as asymmetric),
//   conductance = count x gap_nS. Self-pairs (RIBL, RIBR, VA8 with
//   themselves) carry no current and are dropped (counted).
//
// Neuromuscular junctions: the rows of c302_neuron_muscle.csv whose muscle is
//   one of the 95 body-wall muscles (anatomy::muscle_names()). Weight =
//   count x nmj_weight, negated when the row's transmitter contains "GABA".
//   Rows to MVULVA and MANAL (vulval and anal muscles, not simulated) are
//   skipped and counted. A row whose neuron is pharyngeal is an error: the
//   network has no such neuron.
//
// Counts of 0 are accepted and add nothing. Any malformed input raises
// ConnectomeError "FILE:LINE: what is wrong; allowed: ...": wrong number of
// fields, a missing header column, a count that is not a whole number >= 0,
// an unknown neuron or muscle name, an unknown `type` or `system` value, a
// pair listed twice, a quoting fault. A missing folder or file is named.
#pragma once

#include <filesystem>
#include <stdexcept>

#include "neural/network.hpp"

namespace lockworm::neural {

struct ConnectomeError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct ConnectomeOptions {
  // The folder with the tables; callers pass the CMake cache variable
  // LOCKWORM_CONNECTOME_DIR. Empty is an error, not "the current folder".
  std::filesystem::path dir;

  // Single-synapse conductances in C. elegans are not measured. Network models
  // after Wicks et al. 1996 (e.g. Kunert, Shlizerman & Kutz 2014) use
  // conductances of order 100 pS per synapse and per gap junction and
  // integrate with stiff solvers (their exact values are not re-checked
  // here); in this engine (forward Euler, gains in Q1.14) that would make
  // the hub neurons unusable at millisecond steps. 2.5 pS is chosen so that
  // with the default Neuron (C = 1 pF, gL = 0.1 nS) and a 1 ms neural step the
  // most connected neuron (AVAL: 237 chemical synapses and 113 gap junctions
  // onto it) has a summed per-step gain dt (gL + sum g) / C = 0.975 <= 1: the
  // Euler update is a weighted mean of V and the potentials pulling on it, so
  // without injected current it never overshoots, no V leaves the range of
  // the reversal potentials and no gain sum saturates. The median neuron
  // (17 inputs) then gets about 0.4 gL of synaptic conductance.
  double synapse_nS = 0.0025;
  double gap_nS = 0.0025;

  // The median body-wall muscle receives 12 excitatory NMJ synapses: with
  // 1/12 per synapse it reaches theta = 1 (Network::theta_max) when all its
  // excitatory inputs are fully active. The largest row (13 synapses) stays
  // within the K format (|w| < 2).
  double nmj_weight = 1.0 / 12.0;

  Neuron neuron_defaults;  // copied into every neuron; the name is replaced
};

struct ConnectomeReport {
  int neurons = 0;
  int chemical_edges = 0;
  int chemical_synapses = 0;
  int chemical_signs_from_neuron_table = 0;  // (pre, post) pairs missing from c302
  int inhibitory_edges = 0;
  int gap_pairs = 0;  // kept, self-pairs excluded
  int gap_junctions = 0;
  int gap_pairs_asymmetric = 0;  // one direction missing or counts differing; the larger was kept
  int self_gap_pairs_dropped = 0;
  int nmj_rows = 0;  // body-wall rows kept
  int nmj_synapses = 0;
  int nmj_rows_skipped_non_body_wall = 0;
};

Network load_connectome(const ConnectomeOptions& options, ConnectomeReport* report = nullptr);

}  // namespace lockworm::neural
