// Random engine images for the equivalence tests and the benchmarks: fixed-point values drawn
// so that every format's extremes, saturating sums, reserved entry kinds and
// out-of-order row ends all occur.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "hls/lw_host_port.hpp"

namespace lockworm::hls {

struct RandomSpec {
  int neurons = 8;
  int entries = 32;         // neuron entries
  int muscles = 4;
  int muscle_entries = 8;
  double extreme_fraction = 0.1;  // share of values taken at a format limit
};

// At the given formats: every V and K word within its width, the same
// ranges in mV and in K units at every formats (at the defaults, the words
// the equivalence tests have always used).
void random_engine(std::mt19937_64& rng, const RandomSpec& spec, hls::EngineConfig& config,
                   hls::EngineState& state, const hls::Formats& formats = hls::kDefaultFormats);

// Host writes of new external inputs for one step: a random subset of the
// neurons, including saturated values.
std::vector<std::pair<uint32_t, uint32_t>> random_inputs(std::mt19937_64& rng, int neurons,
                                                         double extreme_fraction,
                                                         const hls::Formats& formats = hls::kDefaultFormats);

// Every output the host can read after a step: V and latch of each neuron,
// theta of each muscle, and the cycle and step registers.
std::vector<uint32_t> read_outputs(hls::HostPort& port, int neurons, int muscles);

}  // namespace lockworm::hls
