// The training run for the Verilated engine's profile feedback
// (rtl/CMakeLists.txt): the host traffic of the closed loop
// (engine/backend.cpp) on the instrumented model. Each network is loaded,
// then every step writes some external drives, runs the engine, and reads
// back every V and theta. The networks are random, of the motor circuit's
// size, the somatic connectome's and the engine's capacity
// (bench/neural_bench.cpp), so the build needs no connectome tables; what
// the counts record (which states the engine passes through, how often the
// host reads and writes) is the same for the real wiring. Each network gets
// about the same number of simulated cycles: trained on the short rows of
// the two smaller networks alone, the model ran the capacity network's
// long rows 4 % slower than without the profile.
#include <cstdio>
#include <exception>
#include <memory>
#include <random>
#include <vector>

#include "engine/rtl_host_port.hpp"
#include "hls/random_image.hpp"

namespace {

void train(const lockworm::hls::RandomSpec& spec, int steps, std::mt19937_64& rng) {
  auto config = std::make_unique<lockworm::hls::EngineConfig>();
  auto state = std::make_unique<lockworm::hls::EngineState>();
  lockworm::hls::random_engine(rng, spec, *config, *state);
  lockworm::engine::RtlHostPort port;
  lockworm::hls::load(port, *config, *state);
  std::vector<uint32_t> v(static_cast<std::size_t>(spec.neurons)), theta(static_cast<std::size_t>(spec.muscles));
  std::uniform_int_distribution<int> neuron(0, spec.neurons - 1);
  std::uniform_int_distribution<uint32_t> drive(0, 0x7ff);
  for (int k = 0; k < steps; ++k) {
    for (int d = 0; d < 8; ++d)
      port.write(lockworm::hls::address(lockworm::hls::kRegionIExt, static_cast<uint32_t>(neuron(rng))), drive(rng));
    port.step();
    port.read_block(lockworm::hls::address(lockworm::hls::kRegionV, 0), v);
    port.read_block(lockworm::hls::address(lockworm::hls::kRegionTheta, 0), theta);
  }
}

}  // namespace

int main() {
  try {
    std::mt19937_64 rng(42);
    train({80, 600, 95, 200, 0.0}, 4000, rng);
    train({282, 3228, 95, 552, 0.0}, 1000, rng);
    train({512, 15384, 128, 1000, 0.0}, 250, rng);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lw_rtl_profile_training: %s\n", e.what());
    return 1;
  }
  return 0;
}
