// Fixed-point extremes of the neural engine, RTL (Verilator) against HLS.
// tests/neural/test_engine.cpp already runs random images in which a share
// of every value sits at a format limit, mixed with ordinary values. What it
// leaves to chance is an image where *every* field is at the same rail at
// once, which is what drives each saturating sum (S, P) and each V/K
// difference into its clamp on every neuron in the same step. These images
// are built here by hand, both twins must agree bit for bit on every output
// of every step, and for the images whose outcome follows from the formats
// alone (hls/lw_formats.hpp) the rail is checked too: saturation, never
// wrap-around.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>

#include "bridge/rtl_host_port.hpp"
#include "tests/neural/random_engine.hpp"

namespace lockworm {
namespace {

constexpr int16_t kHi = 32767;
constexpr int16_t kLo = -32768;
constexpr int kNeurons = 16;
constexpr int kMuscles = 4;
constexpr int kEntriesPerRow = 8;  // a K*K or K*V product at the rails is 2^30: 2 of them fill S or P

struct Corner {
  std::string name;
  int16_t value = 0;       // every signed 16-bit field and state word
  int kind = hls::kKindExc;
  int16_t weight = 0;      // every entry weight
  uint8_t type = 0;        // every neuron graded (0) or bistable (1)
};

void build(const Corner& c, hls::EngineConfig& cfg, hls::EngineState& st) {
  cfg = hls::EngineConfig{};
  st = hls::EngineState{};
  cfg.n_neurons = kNeurons;
  cfg.n_muscles = kMuscles;
  cfg.e_exc = cfg.e_inh = cfg.muscle_alpha = cfg.theta_max = c.value;
  for (int16_t& s : cfg.sigmoid) s = c.value;
  int e = 0;
  for (int n = 0; n < kNeurons; ++n) {
    cfg.k_leak[n] = cfg.e_leak[n] = cfg.v_on[n] = cfg.v_off[n] = c.value;
    cfg.type[n] = c.type;
    st.v[n] = st.i_ext[n] = c.value;
    st.on[n] = 1;
    for (int k = 0; k < kEntriesPerRow; ++k) cfg.entry[e++] = hls::make_entry(c.kind, (n + k) % kNeurons, c.weight);
    cfg.row_end[n] = static_cast<uint16_t>(e);
  }
  for (int m = 0; m < kMuscles; ++m) {
    for (int k = 0; k < kEntriesPerRow; ++k) cfg.entry[e++] = hls::make_entry(hls::kKindExc, k, c.weight);
    cfg.muscle_row_end[m] = static_cast<uint16_t>(e);
    st.theta[m] = c.value < 0 ? 0 : c.value;
  }
}

// Steps both twins from the same image, with the external drive of every
// neuron rewritten at the rail each step (a long saturated input), and
// returns the HLS outputs of the last step.
std::vector<uint32_t> run_both(const Corner& c, int steps) {
  auto cfg = std::make_unique<hls::EngineConfig>();
  auto st = std::make_unique<hls::EngineState>();
  build(c, *cfg, *st);
  hls::HlsHostPort golden;
  neural::RtlHostPort rtl;
  hls::load(golden, *cfg, *st);
  hls::load(rtl, *cfg, *st);
  std::vector<uint32_t> want;
  for (int step = 0; step < steps; ++step) {
    for (int n = 0; n < kNeurons; ++n) {
      const uint32_t a = hls::address(hls::kRegionIExt, static_cast<uint32_t>(n));
      golden.write(a, static_cast<uint16_t>(c.value));
      rtl.write(a, static_cast<uint16_t>(c.value));
    }
    EXPECT_EQ(rtl.step(), golden.step()) << c.name << ": cycles at step " << step;
    want = test::read_outputs(golden, kNeurons, kMuscles);
    const auto got = test::read_outputs(rtl, kNeurons, kMuscles);
    EXPECT_EQ(got, want) << c.name << ": outputs differ at step " << step;
  }
  return want;
}

int16_t v_of(const std::vector<uint32_t>& out, int n) { return static_cast<int16_t>(out[n] & 0xFFFFu); }
int16_t theta_of(const std::vector<uint32_t>& out, int m) {
  return static_cast<int16_t>(out[kNeurons + m] & 0xFFFFu);
}

TEST(FixedPointExtremes, EveryFieldAtOneRailMatchesBitForBit) {
  for (int16_t value : {kHi, kLo, int16_t{0}, int16_t{1}, int16_t{-1}})
    for (int16_t weight : {kHi, kLo})
      for (int kind : {hls::kKindExc, hls::kKindInh, hls::kKindGap, 3})
        for (uint8_t type : {uint8_t{0}, uint8_t{1}}) {
          const Corner c{"value " + std::to_string(value) + " weight " + std::to_string(weight) + " kind " +
                             std::to_string(kind) + " type " + std::to_string(type),
                         value, kind, weight, type};
          run_both(c, 6);
        }
}

// Everything at +max with excitatory entries: the leak term alone is
// k_leak (e_leak - v + i_ext) = max * max, so the sum overflows P and V
// must stay pinned at +max, not wrap to negative; theta follows a
// saturated drive to theta_max = max.
TEST(FixedPointExtremes, PositiveRailsPinNotWrap) {
  const auto out = run_both({"all max", kHi, hls::kKindExc, kHi, 0}, 20);
  for (int n = 0; n < kNeurons; ++n) EXPECT_EQ(v_of(out, n), kHi) << "neuron " << n;
  for (int m = 0; m < kMuscles; ++m) EXPECT_EQ(theta_of(out, m), kHi) << "muscle " << m;
}

// Potentials at -max, the drive at -max and a +max leak gain push V down
// (e_leak - v + i_ext = -max + max - max): it must stay at -max. theta
// never goes below 0, whatever the drive.
TEST(FixedPointExtremes, NegativeRailsPinNotWrap) {
  auto cfg = std::make_unique<hls::EngineConfig>();
  auto st = std::make_unique<hls::EngineState>();
  build({"all min", kLo, hls::kKindExc, kLo, 0}, *cfg, *st);
  for (int n = 0; n < kNeurons; ++n) cfg->k_leak[n] = kHi;
  cfg->muscle_alpha = kHi;
  cfg->theta_max = kHi;
  hls::HlsHostPort golden;
  neural::RtlHostPort rtl;
  hls::load(golden, *cfg, *st);
  hls::load(rtl, *cfg, *st);
  for (int step = 0; step < 20; ++step) {
    EXPECT_EQ(rtl.step(), golden.step());
    const auto want = test::read_outputs(golden, kNeurons, kMuscles);
    ASSERT_EQ(test::read_outputs(rtl, kNeurons, kMuscles), want) << "step " << step;
    for (int n = 0; n < kNeurons; ++n) EXPECT_EQ(v_of(want, n), kLo) << "neuron " << n << " step " << step;
    for (int m = 0; m < kMuscles; ++m) EXPECT_GE(theta_of(want, m), 0) << "muscle " << m;
  }
}

}  // namespace
}  // namespace lockworm
