// The board top over its SPI link against the HLS model behind the same
// register map: a bit-level SPI master configures a random engine image
// through lw_ice40_top (SPI slave + RTL engine, verilated), runs neural steps,
// and every word it reads back must equal what hls::HlsHostPort returns for
// the same writes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "hls/lw_host_port.hpp"
#include "tests/fpga/spi_master.hpp"

namespace lockworm::fpga {
namespace {

using hls::address;
using Writes = std::vector<std::pair<uint32_t, uint32_t>>;

constexpr uint32_t kCtrl = address(hls::kRegionReg, hls::kRegCtrl);
constexpr uint32_t kStatus = address(hls::kRegionReg, hls::kRegStatus);

struct Image {
  std::unique_ptr<hls::EngineConfig> config = std::make_unique<hls::EngineConfig>();
  std::unique_ptr<hls::EngineState> state = std::make_unique<hls::EngineState>();
};

int16_t q(double x, int frac) { return static_cast<int16_t>(std::clamp(x * (1 << frac), -32768.0, 32767.0)); }

// A small random network in realistic ranges (potentials in mV, per-step
// gains well below one), plus a few values at the ends of their formats so
// that the saturating paths are exercised too. `last_row_end`, when given,
// stretches the last neuron's row to that many entries, for a long step.
Image random_image(uint32_t seed, int neurons, int muscles, int per_target, int last_row_end = 0) {
  std::mt19937 rng(seed);
  const auto uni = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  const auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  Image im;
  hls::EngineConfig& c = *im.config;
  hls::EngineState& s = *im.state;
  c.n_neurons = static_cast<uint16_t>(neurons);
  c.n_muscles = static_cast<uint16_t>(muscles);
  c.e_exc = q(0.0, hls::kVFrac);
  c.e_inh = q(-70.0, hls::kVFrac);
  c.muscle_alpha = q(uni(0.05, 0.3), hls::kKFrac);
  c.theta_max = q(uni(0.5, 1.0), hls::kKFrac);
  for (int i = 0; i < hls::kSigmoidSize; ++i) {
    const double v = hls::sign_extend(static_cast<uint32_t>(i ^ 0x80) << 8, 16) / 256.0;
    c.sigmoid[i] = q(1.0 / (1.0 + std::exp(-(v + 35.0) / 8.0)), hls::kKFrac);
  }
  int e = 0;
  for (int i = 0; i < neurons; ++i) {
    c.k_leak[i] = q(uni(0.01, 0.2), hls::kKFrac);
    c.e_leak[i] = q(uni(-60.0, -20.0), hls::kVFrac);
    c.type[i] = static_cast<uint8_t>(pick(4) == 0);
    c.v_on[i] = q(uni(-25.0, -15.0), hls::kVFrac);
    c.v_off[i] = q(uni(-40.0, -30.0), hls::kVFrac);
    s.v[i] = q(uni(-70.0, 10.0), hls::kVFrac);
    s.on[i] = static_cast<uint8_t>(c.type[i] && pick(2) == 0);
    s.i_ext[i] = q(uni(-10.0, 30.0), hls::kVFrac);
    const int n = 1 + pick(per_target);
    for (int k = 0; k < n; ++k) {
      const int kind = pick(3);
      const double w = kind == hls::kKindGap ? uni(0.0, 0.2) : uni(-0.3, 0.3);
      c.entry[e++] = hls::make_entry(kind, pick(neurons), q(w, hls::kKFrac));
    }
    c.row_end[i] = static_cast<uint16_t>(e);
  }
  if (last_row_end > e) {
    for (; e < last_row_end; ++e) c.entry[e] = hls::make_entry(pick(3), pick(neurons), q(uni(-0.01, 0.01), hls::kKFrac));
    c.row_end[neurons - 1] = static_cast<uint16_t>(e);
  }
  // The format's ends: a saturated weight, a clamped potential.
  c.entry[0] = hls::make_entry(hls::kKindExc, pick(neurons), 32767);
  s.v[0] = 32767;
  for (int m = 0; m < muscles; ++m) {
    const int n = 1 + pick(per_target);
    for (int k = 0; k < n; ++k) c.entry[e++] = hls::make_entry(0, pick(neurons), q(uni(-0.5, 1.0), hls::kKFrac));
    c.muscle_row_end[m] = static_cast<uint16_t>(e);
    s.theta[m] = q(uni(0.0, 0.5), hls::kKFrac);
  }
  return im;
}

// Reads every address of `writes` back over the link, in bursts, alternately
// 32- and 16-bit (16-bit only where the value fits), and compares each word
// with the model's answer.
void expect_readback(SpiLink& link, hls::HlsHostPort& model, const Writes& writes) {
  size_t i = 0;
  int burst = 0;
  while (i < writes.size()) {
    size_t j = i + 1;
    while (j < writes.size() && writes[j].first == writes[j - 1].first + 1) ++j;
    const uint32_t base = writes[i].first;
    const int n = static_cast<int>(j - i);
    bool fits16 = true;
    for (size_t k = i; k < j; ++k) fits16 = fits16 && model.read(writes[k].first) <= 0xFFFFu;
    const bool half = fits16 && (burst++ % 2 == 1);
    const auto got = half ? link.read16(base, n) : link.read32(base, n);
    for (int k = 0; k < n; ++k)
      ASSERT_EQ(got[static_cast<size_t>(k)], model.read(base + static_cast<uint32_t>(k)))
          << "address 0x" << std::hex << base + static_cast<uint32_t>(k) << (half ? " (read16)" : " (read32)");
    i = j;
  }
}

struct LinkCase {
  std::string name;
  uint32_t seed;
  int rand_reset;
  SpiTiming timing;
};

// Keeps test names readable in ctest (gtest would print the bytes).
void PrintTo(const LinkCase& c, std::ostream* os) { *os << c.name; }

class SpiLinkEquivalence : public ::testing::TestWithParam<LinkCase> {};

TEST_P(SpiLinkEquivalence, ConfigureAndStepMatchHlsModel) {
  const LinkCase& p = GetParam();
  const int neurons = 12, muscles = 5;
  Image im = random_image(p.seed, neurons, muscles, 6);
  const Writes writes = hls::configuration_writes(*im.config, *im.state);

  hls::HlsHostPort model;
  for (const auto& [a, d] : writes) model.write(a, d);

  Board board(p.rand_reset, static_cast<int>(p.seed));
  SpiMaster master(board, p.timing);
  SpiLink link(master);
  SpiHostPort port(link);

  EXPECT_EQ(link.poll(), status::kTag) << "status after reset: not busy, not done, no link error";
  EXPECT_EQ(port.read(address(hls::kRegionReg, hls::kRegId)), hls::kIdValue);
  link.write_all(writes);
  expect_readback(link, model, writes);
  // Read-only registers and capacities.
  for (uint32_t r = hls::kRegId; r <= hls::kRegMaxMuscles; ++r)
    EXPECT_EQ(port.read(address(hls::kRegionReg, r)), model.read(address(hls::kRegionReg, r))) << "register " << r;

  std::mt19937 rng(p.seed * 7919u);
  // The comparison means little if the network sits still: remember whether
  // V moved and theta left zero.
  bool v_moved = false, theta_nonzero = false;
  std::vector<uint32_t> v_before = link.read32(address(hls::kRegionV, 0), neurons);
  for (int step = 0; step < 6; ++step) {
    // Inputs as a host would write them: a contiguous run of i_ext as one
    // 16-bit burst, and a few scattered single 32-bit writes.
    const int first = std::uniform_int_distribution<int>(0, neurons - 4)(rng);
    std::vector<uint32_t> run;
    for (int k = 0; k < 4; ++k) run.push_back(static_cast<uint16_t>(q(std::uniform_real_distribution<double>(-5, 40)(rng), 8)));
    link.write16(address(hls::kRegionIExt, static_cast<uint32_t>(first)), run);
    for (int k = 0; k < 4; ++k) model.write(address(hls::kRegionIExt, static_cast<uint32_t>(first + k)), run[k]);
    for (int k = 0; k < 2; ++k) {
      const uint32_t a = address(hls::kRegionIExt, static_cast<uint32_t>(std::uniform_int_distribution<int>(0, neurons - 1)(rng)));
      const uint32_t d = static_cast<uint16_t>(q(std::uniform_real_distribution<double>(-20, 20)(rng), 8));
      port.write(a, d);
      model.write(a, d);
    }

    const uint32_t rtl_cycles = port.step();
    const uint32_t hls_cycles = model.step();
    EXPECT_EQ(rtl_cycles, hls_cycles) << "step " << step;
    EXPECT_EQ(rtl_cycles, hls::step_cycles(*im.config));
    EXPECT_TRUE(board.done_pin());
    EXPECT_TRUE(board.led_green_on());

    const auto v = link.read32(address(hls::kRegionV, 0), neurons);
    for (int i = 0; i < neurons; ++i)
      ASSERT_EQ(v[static_cast<size_t>(i)], model.read(address(hls::kRegionV, static_cast<uint32_t>(i))))
          << "V[" << i << "] after step " << step;
    const auto theta = link.read16(address(hls::kRegionTheta, 0), muscles);
    for (int m = 0; m < muscles; ++m)
      ASSERT_EQ(theta[static_cast<size_t>(m)], model.read(address(hls::kRegionTheta, static_cast<uint32_t>(m))))
          << "theta[" << m << "] after step " << step;
    v_moved = v_moved || v != v_before;
    v_before = v;
    for (uint32_t t : theta) theta_nonzero = theta_nonzero || t != 0;
    EXPECT_EQ(port.read(kStatus), model.read(kStatus));
    EXPECT_EQ(port.read(address(hls::kRegionReg, hls::kRegSteps)), static_cast<uint32_t>(step + 1));
  }
  EXPECT_TRUE(v_moved);
  EXPECT_TRUE(theta_nonzero);
  EXPECT_EQ(port.read(kStatus) & hls::kStatusAccessError, 0u);
  EXPECT_EQ(link.poll() & status::kLinkError, 0);
  std::printf("[ spi ] %s: %llu SPI bits, %llu system clocks, %llu status polls\n", p.name.c_str(),
              static_cast<unsigned long long>(master.bits_sent()), static_cast<unsigned long long>(board.cycles()),
              static_cast<unsigned long long>(port.polls()));
}

INSTANTIATE_TEST_SUITE_P(
    Timings, SpiLinkEquivalence,
    ::testing::Values(
        // SCK at its limit, clk/4, with the shortest CS setup the slave allows.
        LinkCase{"fastest", 11, 0, SpiTiming{2, 2, 1, 1, 2, 1}},
        // A master whose clock drifts against ours: half periods of 2 to 5
        // clocks; unreset state random.
        LinkCase{"jittered", 23, 2, SpiTiming{2, 5, 3, 2, 3, 5}},
        LinkCase{"all_ones", 37, 1, SpiTiming{3, 3, 2, 2, 4, 9}}),
    [](const ::testing::TestParamInfo<LinkCase>& info) { return info.param.name; });

// Accesses the engine refuses while a step runs, seen over SPI: the status
// byte shows busy, register reads still answer, memory reads return 0 and
// set the sticky access-error bit, memory writes and a second start are
// dropped. The model never sees the refused accesses, so after the step the
// two must agree again.
TEST(SpiLink, AccessesWhileBusyAreRefusedAndFlagged) {
  const int neurons = 6;
  Image im = random_image(5, neurons, 3, 4, /*last_row_end=*/3000);
  const Writes writes = hls::configuration_writes(*im.config, *im.state);
  hls::HlsHostPort model;
  for (const auto& [a, d] : writes) model.write(a, d);

  Board board;
  SpiMaster master(board);
  SpiLink link(master);
  SpiHostPort port(link);
  link.write_all(writes);

  const uint32_t v1 = address(hls::kRegionV, 1);
  const uint32_t before = port.read(v1);
  port.write(kCtrl, 1);
  ASSERT_EQ(link.poll() & (status::kBusy | status::kDone), status::kBusy);
  EXPECT_TRUE(board.led_red_on());
  EXPECT_FALSE(board.done_pin());
  EXPECT_EQ(port.read(kStatus), hls::kStatusBusy) << "register reads are allowed while busy";
  EXPECT_EQ(port.read(v1), 0u) << "memory reads while busy return 0";
  EXPECT_EQ(port.read(kStatus), hls::kStatusBusy | hls::kStatusAccessError);
  port.write(v1, before ^ 0x1234u);  // dropped
  port.write(kCtrl, 1);              // dropped: no second step
  EXPECT_EQ(link.poll() & status::kBusy, status::kBusy) << "the step should outlast these transactions";
  while ((link.poll() & status::kBusy) != 0) {
  }
  EXPECT_EQ(link.last_status() & status::kDone, status::kDone);
  EXPECT_EQ(port.read(kStatus), hls::kStatusDone | hls::kStatusAccessError);
  port.write(kStatus, hls::kStatusAccessError);  // write 1 to clear
  EXPECT_EQ(port.read(kStatus), hls::kStatusDone);
  EXPECT_EQ(port.read(address(hls::kRegionReg, hls::kRegSteps)), 1u);

  model.step();
  EXPECT_EQ(port.read(address(hls::kRegionReg, hls::kRegCycles)), model.read(address(hls::kRegionReg, hls::kRegCycles)));
  const auto v = link.read32(address(hls::kRegionV, 0), neurons);
  for (int i = 0; i < neurons; ++i)
    EXPECT_EQ(v[static_cast<size_t>(i)], model.read(address(hls::kRegionV, static_cast<uint32_t>(i)))) << "V[" << i << "]";
}

// The link's own checks: malformed transactions touch nothing and are
// reported in the next status byte; a read burst never reads beyond its
// count (a speculative read past a region's end would set the engine's
// access-error bit).
TEST(SpiLink, ProtocolEdgesTouchNothingAndAreReported) {
  Board board;
  SpiMaster master(board);
  SpiLink link(master);
  SpiHostPort port(link);
  const uint32_t sig = address(hls::kRegionSigmoid, 7);
  port.write(sig, 0x1111u);
  EXPECT_EQ(link.poll(), status::kTag);

  // Unknown command byte.
  const std::vector<uint8_t> junk = {0x55, 0x00, 0x00, 0x01, 0xAB, 0xCD};
  master.transfer(junk);
  EXPECT_EQ(link.poll(), status::kTag | status::kLinkError);
  EXPECT_EQ(link.poll(), status::kTag) << "the flag describes only the previous transaction";

  // A no-op followed by more bytes is not an error.
  const std::vector<uint8_t> nop = {0x00, 0xFF, 0xFF};
  master.transfer(nop);
  EXPECT_EQ(link.poll(), status::kTag);

  // A write that stops inside its word drops that word (the word is bytes
  // 6 to 9 of the frame, after the command, address and count).
  const uint32_t word = 0x2222u;
  auto frame = SpiLink::write_frame(sig, std::span(&word, 1), false, false);
  master.transfer_bits(frame, 10 * 8 - 3);
  EXPECT_EQ(link.poll(), status::kTag | status::kLinkError);
  EXPECT_EQ(port.read(sig), 0x1111u);

  // A transaction cut inside the header.
  master.transfer_bits(frame, 20);
  EXPECT_EQ(link.poll(), status::kTag | status::kLinkError);

  // Address bits above the port's 18 must be zero; nothing aliases.
  frame = SpiLink::write_frame(sig | (1u << 20), std::span(&word, 1), false, false);
  master.transfer(frame);
  EXPECT_EQ(link.poll(), status::kTag | status::kLinkError);
  EXPECT_EQ(port.read(sig), 0x1111u);

  // Fixed address: every word of the burst goes to one register.
  const std::vector<uint32_t> three = {0x10u, 0x20u, 0x30u};
  link.write16(sig, three, /*fixed=*/true);
  EXPECT_EQ(port.read(sig), 0x30u);
  EXPECT_EQ(port.read(sig + 1), 0u);
  const auto polled = link.read32(kStatus, 3, /*fixed=*/true);
  EXPECT_EQ(polled, std::vector<uint32_t>(3, 0u));

  // Burst ending at the last register, then clocked two words further: after
  // the burst's CRC those read as zero and no access beyond the count
  // reaches the engine.
  const uint32_t last = address(hls::kRegionReg, hls::kRegMaxMuscles);
  const auto miso = master.transfer(SpiLink::read_frame(last - 1, 2, false, false, /*extra_words=*/2));
  const auto word_at = [&](size_t k) {
    const size_t i = frame::kReadData + 4 * k;
    return (uint32_t{miso[i]} << 24) | (uint32_t{miso[i + 1]} << 16) | (uint32_t{miso[i + 2]} << 8) | miso[i + 3];
  };
  EXPECT_EQ(miso[frame::kReadAck], frame::kAckOk);
  EXPECT_EQ(word_at(0), static_cast<uint32_t>(hls::kMaxEntries));
  EXPECT_EQ(word_at(1), static_cast<uint32_t>(hls::kMaxMuscles));
  const size_t crc_at = frame::kReadData + 8;
  EXPECT_EQ((miso[crc_at] << 8) | miso[crc_at + 1], crc16(std::span(miso).first(crc_at)));
  ASSERT_EQ(miso.size(), crc_at + 2 + 8);
  for (size_t i = crc_at + 2; i < miso.size(); ++i) EXPECT_EQ(miso[i], 0) << "MISO byte " << i;
  EXPECT_EQ(link.poll(), status::kTag) << "reading past the count is allowed";
  EXPECT_EQ(port.read(last), static_cast<uint32_t>(hls::kMaxMuscles));  // a one-word burst at the end
  EXPECT_EQ(port.read(kStatus), 0u) << "no read beyond the burst reached the engine";
  // The same offset read on purpose is out of range: the engine flags it.
  EXPECT_EQ(port.read(last + 1), 0u);
  EXPECT_EQ(port.read(kStatus), hls::kStatusAccessError);
}

}  // namespace
}  // namespace lockworm::fpga
