// Fixed-point extremes of the neural engine, RTL (Verilator) against HLS.
// tests/engine/test_engine.cpp already runs random images in which a share
// of every value sits at a format limit, mixed with ordinary values. What it
// leaves to chance is an image where *every* field is at the same rail at
// once, which is what drives each saturating sum (S, P) and each V/K
// difference into its clamp on every neuron in the same step. These images
// are built here by hand, both twins must agree bit for bit on every output
// of every step, and for the images whose outcome follows from the formats
// alone (hls/lw_formats.hpp) the rail is checked too: saturation, never
// wrap-around. All of it at the default formats (V Q7.8 / K Q1.14, both 16
// bits) and at V Q7.6 / K Q1.10 (14 and 12 bits: the V and K rails differ),
// the second Verilator model.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/rtl_host_port.hpp"
#include "hls/random_image.hpp"

namespace lockworm {
namespace {

constexpr int kNeurons = 16;
constexpr int kMuscles = 4;
constexpr int kEntriesPerRow = 8;  // a K*K or K*V product at the rails is 2^(S or P width - 2): 2 of them fill S or P

constexpr hls::Formats kNarrow{6, 10};
const hls::Formats kAllFormats[] = {hls::kDefaultFormats, kNarrow};

// Where a field sits in its format: a rail, zero, or one LSB either side.
enum class Rail { hi, lo, zero, plus_lsb, minus_lsb };
int32_t word(Rail r, int width) {
  switch (r) {
    case Rail::hi: return (int32_t{1} << (width - 1)) - 1;
    case Rail::lo: return -(int32_t{1} << (width - 1));
    case Rail::zero: return 0;
    case Rail::plus_lsb: return 1;
    case Rail::minus_lsb: return -1;
  }
  return 0;
}
const char* rail_name(Rail r) {
  switch (r) {
    case Rail::hi: return "max";
    case Rail::lo: return "min";
    case Rail::zero: return "0";
    case Rail::plus_lsb: return "+1";
    case Rail::minus_lsb: return "-1";
  }
  return "?";
}

struct Corner {
  std::string name;
  Rail value = Rail::zero;  // every V and K field and state word, each at its own format's rail
  int kind = hls::kKindExc;
  Rail weight = Rail::zero;  // every entry weight (K)
  uint8_t type = 0;          // every neuron graded (0) or bistable (1)
};

void build(const hls::Formats& f, const Corner& c, hls::EngineConfig& cfg, hls::EngineState& st) {
  const int32_t v = word(c.value, f.v_width());
  const int32_t k = word(c.value, f.k_width());
  const int32_t w = word(c.weight, f.k_width());
  cfg = hls::EngineConfig{};
  st = hls::EngineState{};
  cfg.n_neurons = kNeurons;
  cfg.n_muscles = kMuscles;
  cfg.e_exc = cfg.e_inh = v;
  cfg.muscle_alpha = cfg.theta_max = k;
  for (int32_t& s : cfg.sigmoid) s = k;
  int e = 0;
  for (int n = 0; n < kNeurons; ++n) {
    cfg.k_leak[n] = k;
    cfg.e_leak[n] = cfg.v_on[n] = cfg.v_off[n] = v;
    cfg.type[n] = c.type;
    st.v[n] = st.i_ext[n] = v;
    st.on[n] = 1;
    for (int j = 0; j < kEntriesPerRow; ++j) cfg.entry[e++] = hls::make_entry(f, c.kind, (n + j) % kNeurons, w);
    cfg.row_end[n] = static_cast<uint16_t>(e);
  }
  for (int m = 0; m < kMuscles; ++m) {
    for (int j = 0; j < kEntriesPerRow; ++j) cfg.entry[e++] = hls::make_entry(f, hls::kKindExc, j, w);
    cfg.muscle_row_end[m] = static_cast<uint16_t>(e);
    st.theta[m] = k < 0 ? 0 : k;
  }
}

// Steps both twins from the same image, with the external drive of every
// neuron rewritten at the rail each step (a long saturated input), and
// returns the HLS outputs of the last step.
std::vector<uint32_t> run_both(const hls::Formats& f, const Corner& c, int steps) {
  auto cfg = std::make_unique<hls::EngineConfig>();
  auto st = std::make_unique<hls::EngineState>();
  build(f, c, *cfg, *st);
  hls::HlsHostPort golden(f);
  engine::RtlHostPort rtl({}, f);
  hls::load(golden, f, *cfg, *st);
  hls::load(rtl, f, *cfg, *st);
  const uint32_t drive = hls::low_bits(static_cast<uint32_t>(word(c.value, f.v_width())), f.v_width());
  std::vector<uint32_t> want;
  for (int step = 0; step < steps; ++step) {
    for (int n = 0; n < kNeurons; ++n) {
      const uint32_t a = hls::address(hls::kRegionIExt, static_cast<uint32_t>(n));
      golden.write(a, drive);
      rtl.write(a, drive);
    }
    EXPECT_EQ(rtl.step(), golden.step()) << c.name << ": cycles at step " << step;
    want = hls::read_outputs(golden, kNeurons, kMuscles);
    const auto got = hls::read_outputs(rtl, kNeurons, kMuscles);
    EXPECT_EQ(got, want) << c.name << ": outputs differ at step " << step;
  }
  return want;
}

int32_t v_of(const hls::Formats& f, const std::vector<uint32_t>& out, int n) {
  return hls::sign_extend(out[n], f.v_width());
}
int32_t theta_of(const hls::Formats& f, const std::vector<uint32_t>& out, int m) {
  return hls::sign_extend(out[kNeurons + m], f.k_width());
}

std::string label(const hls::Formats& f) { return hls::format_name(f) + ": "; }

TEST(FixedPointExtremes, EveryFieldAtOneRailMatchesBitForBit) {
  for (const hls::Formats& f : kAllFormats)
    for (Rail value : {Rail::hi, Rail::lo, Rail::zero, Rail::plus_lsb, Rail::minus_lsb})
      for (Rail weight : {Rail::hi, Rail::lo})
        for (int kind : {hls::kKindExc, hls::kKindInh, hls::kKindGap, 3})
          for (uint8_t type : {uint8_t{0}, uint8_t{1}}) {
            const Corner c{label(f) + "value " + rail_name(value) + " weight " + rail_name(weight) + " kind " +
                               std::to_string(kind) + " type " + std::to_string(type),
                           value, kind, weight, type};
            run_both(f, c, 6);
          }
}

// Everything at +max with excitatory entries: the leak term alone is
// k_leak (e_leak - v + i_ext) = max * max, so the sum overflows P and V
// must stay pinned at +max, not wrap to negative; theta follows a
// saturated drive to theta_max = max.
TEST(FixedPointExtremes, PositiveRailsPinNotWrap) {
  for (const hls::Formats& f : kAllFormats) {
    const auto out = run_both(f, {label(f) + "all max", Rail::hi, hls::kKindExc, Rail::hi, 0}, 20);
    for (int n = 0; n < kNeurons; ++n) EXPECT_EQ(v_of(f, out, n), word(Rail::hi, f.v_width())) << label(f) << n;
    for (int m = 0; m < kMuscles; ++m) EXPECT_EQ(theta_of(f, out, m), word(Rail::hi, f.k_width())) << label(f) << m;
  }
}

// Potentials at -max, the drive at -max and a +max leak gain push V down
// (e_leak - v + i_ext = -max + max - max): it must stay at -max. theta
// never goes below 0, whatever the drive.
TEST(FixedPointExtremes, NegativeRailsPinNotWrap) {
  for (const hls::Formats& f : kAllFormats) {
    auto cfg = std::make_unique<hls::EngineConfig>();
    auto st = std::make_unique<hls::EngineState>();
    build(f, {"all min", Rail::lo, hls::kKindExc, Rail::lo, 0}, *cfg, *st);
    const int32_t k_hi = word(Rail::hi, f.k_width());
    for (int n = 0; n < kNeurons; ++n) cfg->k_leak[n] = k_hi;
    cfg->muscle_alpha = k_hi;
    cfg->theta_max = k_hi;
    hls::HlsHostPort golden(f);
    engine::RtlHostPort rtl({}, f);
    hls::load(golden, f, *cfg, *st);
    hls::load(rtl, f, *cfg, *st);
    for (int step = 0; step < 20; ++step) {
      EXPECT_EQ(rtl.step(), golden.step());
      const auto want = hls::read_outputs(golden, kNeurons, kMuscles);
      ASSERT_EQ(hls::read_outputs(rtl, kNeurons, kMuscles), want) << label(f) << "step " << step;
      for (int n = 0; n < kNeurons; ++n)
        EXPECT_EQ(v_of(f, want, n), word(Rail::lo, f.v_width())) << label(f) << "neuron " << n << " step " << step;
      for (int m = 0; m < kMuscles; ++m) EXPECT_GE(theta_of(f, want, m), 0) << label(f) << "muscle " << m;
    }
  }
}

}  // namespace
}  // namespace lockworm
