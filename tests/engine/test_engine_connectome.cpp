// The real nervous system on both engines: the full somatic connectome
// (282 neurons, Varshney 2011 chemical synapses and symmetrised gap
// junctions, c302 neuromuscular junctions) compiled for a 1 ms neural step,
// with the B-type motor neurons bistable, driven through its touch and
// command neurons for 10,000 steps. RTL and HLS must agree on every V, latch
// and theta of every step, and the cycle count must equal the formula.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "neural/connectome.hpp"
#include "engine/rtl_host_port.hpp"

namespace lockworm::neural {

using namespace lockworm::engine;

namespace {

TEST(EngineConnectome, RtlMatchesHlsForTenThousandSteps) {
  const std::filesystem::path dir = LOCKWORM_CONNECTOME_DIR;
  if (!std::filesystem::is_directory(dir))
    GTEST_SKIP() << "connectome tables not found in " << dir << " (set LOCKWORM_CONNECTOME_DIR)";
  ConnectomeOptions options;
  options.dir = dir;
  Network net = load_connectome(options);
  for (Neuron& n : net.neurons) {
    if (n.name.rfind("VB", 0) == 0 || n.name.rfind("DB", 0) == 0) {
      n.model = NeuronModel::bistable;
      n.on_mV = -33.0;
      n.off_mV = -37.0;
    }
  }
  const CompiledNetwork img = compile(net, 1e-3);
  const int neurons = static_cast<int>(net.neurons.size());
  const int muscles = net.muscle_count;
  ASSERT_EQ(neurons, 282);
  ASSERT_EQ(img.saturating_targets, 0);

  hls::HlsHostPort golden;
  RtlHostPort rtl;
  hls::load(golden, *img.config, *img.state);
  hls::load(rtl, *img.config, *img.state);
  const uint32_t formula = hls::step_cycles(*img.config);
  // 2194 chemical + 2 x 514 gap (517 pairs less 3 self-pairs) + 552 neuromuscular entries,
  // two per cycle: between every row odd and every row even.
  EXPECT_EQ(hls::entries_visited(*img.config), 3774);
  EXPECT_GE(formula, (3774u - 282 - 95) / 2 + 282 + 95 + hls::kStepOverheadCycles);
  EXPECT_LE(formula, hls::step_cycles_at_most(282, 95, 3774));

  std::vector<int> inputs;
  for (const char* name : {"ALML", "ALMR", "AVM", "PLML", "PLMR", "PVM", "AVBL", "AVBR", "AVAL", "AVAR", "ASHL", "ASHR"})
    inputs.push_back(net.find(name));
  ASSERT_TRUE(std::none_of(inputs.begin(), inputs.end(), [](int i) { return i < 0; }));

  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> drive(-20.0, 40.0);
  std::vector<double> lo(static_cast<std::size_t>(neurons), 1e9), hi(static_cast<std::size_t>(neurons), -1e9);
  int latched = 0;
  int16_t theta_peak = 0;
  for (int step = 0; step < 10000; ++step) {
    if (step % 25 == 0) {
      for (int i : inputs) {
        const uint32_t word = static_cast<uint16_t>(to_v(drive(rng)));
        golden.write(hls::address(hls::kRegionIExt, static_cast<uint32_t>(i)), word);
        rtl.write(hls::address(hls::kRegionIExt, static_cast<uint32_t>(i)), word);
      }
    }
    golden.step();
    ASSERT_EQ(rtl.step(), formula) << "step " << step;
    for (int i = 0; i < neurons; ++i) {
      const uint32_t a = hls::address(hls::kRegionV, static_cast<uint32_t>(i));
      const uint32_t want = golden.read(a);
      ASSERT_EQ(rtl.read(a), want) << net.neurons[static_cast<std::size_t>(i)].name << " at step " << step;
      const double v = from_v(static_cast<int16_t>(want & 0xFFFFu));
      lo[static_cast<std::size_t>(i)] = std::min(lo[static_cast<std::size_t>(i)], v);
      hi[static_cast<std::size_t>(i)] = std::max(hi[static_cast<std::size_t>(i)], v);
      latched += static_cast<int>(want >> 16);
    }
    for (int m = 0; m < muscles; ++m) {
      const uint32_t a = hls::address(hls::kRegionTheta, static_cast<uint32_t>(m));
      const uint32_t want = golden.read(a);
      ASSERT_EQ(rtl.read(a), want) << "theta of muscle " << m << " at step " << step;
      theta_peak = std::max(theta_peak, static_cast<int16_t>(want));
    }
  }
  // The comparison means something only if the network was active.
  int moved = 0;
  for (int i = 0; i < neurons; ++i) moved += hi[static_cast<std::size_t>(i)] - lo[static_cast<std::size_t>(i)] > 0.5;
  EXPECT_GT(moved, 100) << "neurons whose V moved by more than 0.5 mV";
  EXPECT_GT(latched, 0) << "no bistable neuron ever switched on";
  EXPECT_GT(theta_peak, 0);
  RecordProperty("neurons_moved", moved);
  RecordProperty("rtl_cycles", std::to_string(rtl.cycles()));
}

}  // namespace
}  // namespace lockworm::neural
