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
        // SCK at its limit, 1.25 clk (30 MHz), with the shortest CS setup,
        // hold and idle times the slave allows.
        LinkCase{"fastest", 11, 0, SpiTiming{16'667, 16'667, clocks_ps(1), 0, clocks_ps(8), 1}},
        // A master whose clock drifts against ours: half periods of 0.4 to
        // 2.5 clocks (30 to 4.8 MHz); unreset state random.
        LinkCase{"jittered", 23, 2, SpiTiming{16'667, 104'167, clocks_ps(3), clocks_ps(2), clocks_ps(10), 5}},
        // A slow master (2 MHz): a byte's toggles cross long before MISO
        // loads the next byte, the other end of the hand-over's timing.
        LinkCase{"slow_all_ones", 37, 1, SpiTiming{250'000, 250'000, clocks_ps(2), clocks_ps(2), clocks_ps(12), 9}}),
    [](const ::testing::TestParamInfo<LinkCase>& info) { return info.param.name; });

// One closed-loop step at the full connectome's sizes (rtl/fpga/README.md,
// "SPI time per neural step"): 20 sensory inputs in as one 16-bit burst, the
// start, the poll, the 95 theta words out as one read, at the slave's fastest
// SCK. The time is the board's simulated time, so it is a property of the
// protocol and the timing, not of this machine; theta must match the model.
TEST(SpiLink, ClosedLoopStepTrafficAtFullSpeed) {
  constexpr int kInputs = 20, kMuscles = 95;
  Image im = random_image(77, kInputs, kMuscles, 3);
  const Writes writes = hls::configuration_writes(*im.config, *im.state);
  hls::HlsHostPort model;
  for (const auto& [a, d] : writes) model.write(a, d);
  Board board;
  SpiMaster master(board);  // SCK 30 MHz, the shortest CS times
  SpiLink link(master);
  SpiHostPort port(link);
  link.write_all(writes);

  std::vector<uint32_t> in;
  for (int k = 0; k < kInputs; ++k) in.push_back(static_cast<uint16_t>(q(1.0 + k, hls::kVFrac)));
  for (int k = 0; k < kInputs; ++k) model.write(address(hls::kRegionIExt, static_cast<uint32_t>(k)), in[static_cast<size_t>(k)]);
  model.step();

  const int64_t t0 = board.now_ps();
  const uint64_t bits0 = master.bits_sent();
  link.write16(address(hls::kRegionIExt, 0), in);
  link.write16(kCtrl, std::vector<uint32_t>{1u});
  const int64_t t_started = board.now_ps();
  const uint64_t bits_in = master.bits_sent() - bits0;
  while ((link.poll() & (status::kBusy | status::kDone)) != status::kDone) {
  }
  const int64_t t_done = board.now_ps();
  const uint64_t bits_polls = master.bits_sent() - bits0 - bits_in;
  const auto theta = link.read16(address(hls::kRegionTheta, 0), kMuscles);
  const int64_t t_end = board.now_ps();
  const uint64_t bits_out = master.bits_sent() - bits0 - bits_in - bits_polls;
  for (int m = 0; m < kMuscles; ++m)
    ASSERT_EQ(theta[static_cast<size_t>(m)], model.read(address(hls::kRegionTheta, static_cast<uint32_t>(m)))) << "theta[" << m << "]";
  EXPECT_EQ(link.retries(), 0u);
  // The frames' sizes as rtl/fpga/README.md counts them: a write is 6 header
  // bytes, its words, 2 CRC bytes and the ack; a read 8 header bytes, the
  // ack, a pad byte, its words and 2 CRC bytes.
  EXPECT_EQ(bits_in, 8u * ((6 + 2 * kInputs + 3) + (6 + 2 + 3)));
  EXPECT_EQ(bits_out, 8u * (10 + 2 * kMuscles + 2));
  const double spi_us = static_cast<double>((t_started - t0) + (t_end - t_done)) * 1e-6;
  std::printf("[ spi ] closed-loop step at SCK 30 MHz, clk 24 MHz: %llu bytes in, %llu out, %llu of polls; "
              "%.1f us of SPI besides the polls\n",
              static_cast<unsigned long long>(bits_in / 8), static_cast<unsigned long long>(bits_out / 8),
              static_cast<unsigned long long>(bits_polls / 8), spi_us);
}

// Accesses the engine refuses while a step runs, seen over SPI: the status
// byte shows busy, register reads still answer, memory reads return 0 and
// set the sticky access-error bit, memory writes and a second start are
// dropped. The model never sees the refused accesses, so after the step the
// two must agree again.
TEST(SpiLink, AccessesWhileBusyAreRefusedAndFlagged) {
  const int neurons = 6;
  Image im = random_image(5, neurons, 3, 4, /*last_row_end=*/6000);  // two entries a cycle: ~3000 cycles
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


// ---- the frame check (CRC-16/CCITT-FALSE on every frame) ----

// One board with the default timing, its link and the host port over it.
class LinkRig : public ::testing::Test {
 protected:
  Board board;
  SpiMaster master{board};
  SpiLink link{master};
  SpiHostPort port{link};
};
class SpiLinkCrc : public LinkRig {};
class SpiLinkFaults : public LinkRig {};

// The published check value of the catalogue of parametrised CRCs
// (reveng.sourceforge.io, CRC-16/IBM-3740 alias CCITT-FALSE), and the
// property the slave relies on: a stream followed by its own CRC leaves zero.
TEST(SpiLinkCrcCheck, MatchesPublishedCheckValue) {
  const std::string check = "123456789";
  const std::vector<uint8_t> bytes(check.begin(), check.end());
  EXPECT_EQ(crc16(bytes), 0x29B1);
  EXPECT_EQ(crc16({}), 0xFFFF);
  std::vector<uint8_t> with = bytes;
  with.push_back(0x29);
  with.push_back(0xB1);
  EXPECT_EQ(crc16(with), 0x0000);
}

std::vector<uint8_t> flipped(std::vector<uint8_t> f, size_t bit) {
  f[bit / 8] ^= static_cast<uint8_t>(0x80u >> (bit % 8));
  return f;
}

uint32_t be32(const std::vector<uint8_t>& b, size_t i) {
  return (uint32_t{b[i]} << 24) | (uint32_t{b[i + 1]} << 16) | (uint32_t{b[i + 2]} << 8) | b[i + 3];
}

// The RTL's CRC against the C++ one on random frames, as raw bytes: the
// slave acks every frame whose CRC the C++ computed and refuses the same
// frame with any one bit of that CRC changed; the CRC the slave sends after
// a read equals the C++ CRC of the bytes received before it.
TEST_F(SpiLinkCrc, RtlAgreesWithCppOnRandomFrames) {
  std::mt19937 rng(4242);
  const auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  int refused = 0, acked = 0, reads = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const bool half = pick(0, 1) == 1;
    const int n = pick(1, frame::kMaxBurst);
    const uint32_t base = address(hls::kRegionEntry, static_cast<uint32_t>(pick(0, hls::kMaxEntries - frame::kMaxBurst)));
    std::vector<uint32_t> words;
    for (int k = 0; k < n; ++k) words.push_back(static_cast<uint32_t>(rng()) & (half ? 0xFFFFu : 0xFFFFFFFFu));
    const auto f = SpiLink::write_frame(base, words, half, false);
    const size_t crc_bit0 = (f.size() - 3) * 8;
    if (trial % 4 == 0) {
      for (size_t b = 0; b < 16; ++b) {
        const auto miso = master.transfer(flipped(f, crc_bit0 + b));
        ASSERT_EQ(miso.back(), frame::kAckBad) << "trial " << trial << ", CRC bit " << b;
        ++refused;
      }
    }
    const auto miso = master.transfer(f);
    master.idle(frame::commit_clocks(n));
    ASSERT_EQ(miso.back(), frame::kAckOk) << "trial " << trial << ": " << n << (half ? " 16-bit" : " 32-bit") << " words";
    ++acked;
    // Read back raw, 32-bit, and check the slave's MISO CRC.
    const auto r = master.transfer(SpiLink::read_frame(base, n, false, false));
    ASSERT_EQ(r[frame::kReadAck], frame::kAckOk);
    const size_t end = frame::kReadData + 4 * static_cast<size_t>(n);
    ASSERT_EQ((r[end] << 8) | r[end + 1], crc16(std::span(r).first(end))) << "trial " << trial;
    ++reads;
    for (int k = 0; k < n; ++k) ASSERT_EQ(be32(r, frame::kReadData + 4 * static_cast<size_t>(k)), words[static_cast<size_t>(k)]);
  }
  EXPECT_EQ(link.poll() & status::kCrcError, 0) << "the last frame was a good read";
  std::printf("[ crc ] %d frames acked, %d with a wrong CRC refused, %d read CRCs checked\n", acked, refused, reads);
}

// Every single-bit error in the checked part of a write frame (command,
// address, count, data, CRC; the ack byte's MOSI is not looked at) is
// refused: the slave's count of applied writes does not move, the next
// status byte flags the frame, and reading back shows the old words both at
// the target and where the corrupted address would have put them.
TEST_F(SpiLinkFaults, CorruptedWriteIsRefusedAndNeverReachesMemory) {
  const uint32_t base = address(hls::kRegionEntry, 0x155);
  const std::vector<uint32_t> old = {0x01020304u, 0x05060708u};
  const std::vector<uint32_t> neu = {0xCAFEF00Du, 0x8BADF00Du};
  link.write32(base, old);
  link.poll();
  const uint8_t seq = link.write_counter();
  const auto f = SpiLink::write_frame(base, neu, false, false);
  for (size_t bit = 0; bit < (f.size() - 1) * 8; ++bit) {
    const auto bad = flipped(f, bit);
    const auto miso = master.transfer(bad);
    master.idle(frame::commit_clocks(2));
    EXPECT_NE(miso.back(), frame::kAckOk) << "bit " << bit;
    const uint8_t s = link.poll();
    // A command byte turned into the no-op makes the rest don't-care bytes.
    if (bad[0] != cmd::kNop) {
      ASSERT_NE(s & (status::kCrcError | status::kLinkError), 0) << "bit " << bit << ": status " << int{s};
    }
    ASSERT_EQ(link.write_counter(), seq) << "bit " << bit << ": a write was applied";
    ASSERT_EQ(link.read32(base, 2), old) << "bit " << bit;
    if (bit >= 8 && bit < 32) {
      // An address bit: where the frame would have written.
      const uint32_t a = (uint32_t{bad[1]} << 16) | (uint32_t{bad[2]} << 8) | bad[3];
      if (a < (1u << 18)) {
        const auto there = link.read32(a, 2);
        EXPECT_NE(there, neu) << "bit " << bit << " wrote to 0x" << std::hex << a;
      }
    }
  }
  // The same frame unharmed goes in.
  master.transfer(f);
  master.idle(frame::commit_clocks(2));
  EXPECT_EQ(link.poll() & (status::kCrcError | status::kLinkError), 0);
  EXPECT_EQ(link.write_counter(), static_cast<uint8_t>(seq + 1));
  EXPECT_EQ(link.read32(base, 2), neu);
}

// A write is applied only when CS rises right after its ack byte: a frame
// cut inside its CRC or ack, one with a byte too many (what a corrupted,
// smaller count looks like to the slave) and counts out of range are
// refused and flagged as malformed.
TEST_F(SpiLinkFaults, WriteFramesOfTheWrongLengthAreRefused) {
  const uint32_t sig = address(hls::kRegionSigmoid, 9);
  port.write(sig, 0x1111u);
  link.poll();
  const uint8_t seq = link.write_counter();
  const uint32_t word = 0x2222u;
  auto f = SpiLink::write_frame(sig, std::span(&word, 1), true, false);
  const auto expect_refused = [&](const char* what) {
    master.idle(frame::commit_clocks(1));
    EXPECT_EQ(link.poll(), status::kTag | status::kLinkError) << what;
    EXPECT_EQ(link.write_counter(), seq) << what;
    EXPECT_EQ(port.read(sig), 0x1111u) << what;
  };
  master.transfer_bits(f, (f.size() - 2) * 8 - 5);
  expect_refused("cut inside the CRC");
  master.transfer_bits(f, f.size() * 8 - 3);
  expect_refused("cut inside the ack byte");
  auto longer = f;
  longer.push_back(0);
  master.transfer(longer);
  expect_refused("one byte too many");
  master.transfer_bits(longer, f.size() * 8 + 1);
  expect_refused("one bit too many");
  std::vector<uint32_t> many(frame::kMaxBurst + 1, 0x3333u);
  f = SpiLink::write_frame(sig, many, true, false);
  master.transfer(f);
  expect_refused("more words than the buffer holds");
  f = SpiLink::write_frame(sig, {}, true, false);
  master.transfer(f);
  expect_refused("no words");
}

// Configures the engine over a link whose lines flip bits (or not), checks
// every word it reads back against the model, then runs closed-loop steps
// and records what the host sees.
struct LoopTrace {
  std::vector<std::vector<uint32_t>> v, theta;
  std::vector<uint32_t> cycles;
  uint64_t retries = 0, mosi_flips = 0, miso_flips = 0, bits = 0;
};

LoopTrace run_loop(uint32_t seed, const BitFlips* flips, int steps) {
  const int neurons = 12, muscles = 5;
  Image im = random_image(seed, neurons, muscles, 6);
  const Writes writes = hls::configuration_writes(*im.config, *im.state);
  hls::HlsHostPort model;
  for (const auto& [a, d] : writes) model.write(a, d);
  Board board(0, static_cast<int>(seed));
  SpiMaster master(board, SpiTiming{16'667, 25'000, clocks_ps(2), clocks_ps(2), clocks_ps(8), seed});
  if (flips) master.set_flips(*flips);
  SpiLink link(master);
  SpiHostPort port(link);
  LoopTrace t;
  link.write_all(writes);
  expect_readback(link, model, writes);
  std::mt19937 rng(seed * 7919u);
  for (int step = 0; step < steps; ++step) {
    std::vector<uint32_t> in;
    for (int k = 0; k < neurons; ++k)
      in.push_back(static_cast<uint16_t>(q(std::uniform_real_distribution<double>(-5, 40)(rng), 8)));
    link.write16(address(hls::kRegionIExt, 0), in);
    for (int k = 0; k < neurons; ++k) model.write(address(hls::kRegionIExt, static_cast<uint32_t>(k)), in[static_cast<size_t>(k)]);
    t.cycles.push_back(port.step());
    EXPECT_EQ(t.cycles.back(), model.step()) << "step " << step;
    t.v.push_back(link.read32(address(hls::kRegionV, 0), neurons));
    t.theta.push_back(link.read16(address(hls::kRegionTheta, 0), muscles));
    for (int i = 0; i < neurons; ++i)
      EXPECT_EQ(t.v.back()[static_cast<size_t>(i)], model.read(address(hls::kRegionV, static_cast<uint32_t>(i))))
          << "V[" << i << "] after step " << step;
    for (int m = 0; m < muscles; ++m)
      EXPECT_EQ(t.theta.back()[static_cast<size_t>(m)], model.read(address(hls::kRegionTheta, static_cast<uint32_t>(m))))
          << "theta[" << m << "] after step " << step;
  }
  EXPECT_EQ(port.read(address(hls::kRegionReg, hls::kRegSteps)), static_cast<uint32_t>(steps)) << "no step ran twice";
  t.retries = link.retries();
  t.mosi_flips = master.mosi_flips();
  t.miso_flips = master.miso_flips();
  t.bits = master.bits_sent();
  return t;
}

// Bit errors on both lines, at rates that corrupt a good share of the
// frames: with the retries, configuration and steps are bit-exact with the
// same run over a clean link (and with the model).
TEST_F(SpiLinkFaults, RetriesMakeConfigureAndStepBitExact) {
  const LoopTrace clean = run_loop(11, nullptr, 6);
  ASSERT_EQ(clean.retries, 0u);
  for (uint32_t seed : {1u, 2u, 3u}) {
    const BitFlips flips{2e-4, 2e-4, seed};
    const LoopTrace noisy = run_loop(11, &flips, 6);
    EXPECT_GT(noisy.mosi_flips, 0u);
    EXPECT_GT(noisy.miso_flips, 0u);
    EXPECT_GT(noisy.retries, 0u) << "seed " << seed << ": the flips should have cost retries";
    EXPECT_EQ(noisy.cycles, clean.cycles) << "seed " << seed;
    EXPECT_EQ(noisy.v, clean.v) << "seed " << seed;
    EXPECT_EQ(noisy.theta, clean.theta) << "seed " << seed;
    std::printf("[ crc ] flips seed %u: %llu MOSI and %llu MISO bits flipped, %llu frames sent again, %llu SPI bits "
                "(clean %llu)\n",
                seed, static_cast<unsigned long long>(noisy.mosi_flips), static_cast<unsigned long long>(noisy.miso_flips),
                static_cast<unsigned long long>(noisy.retries), static_cast<unsigned long long>(noisy.bits),
                static_cast<unsigned long long>(clean.bits));
  }
}

// A link that corrupts every frame (one MOSI bit in each, or noise on
// MISO): the host gives up after its attempts with an error naming the
// transaction, its address and the attempt count, and nothing of the
// refused write reached the engine.
TEST_F(SpiLinkFaults, BrokenLinkEndsWithClearError) {
  const uint32_t a = address(hls::kRegionVOn, 3);
  port.write(a, 0x0123u);
  link.poll();
  const uint8_t seq = link.write_counter();

  // Runs `transaction` over the broken line; it must end in LinkError whose
  // message names the transaction and the attempts made.
  const auto expect_link_error = [](const char* line, const std::string& names, const auto& transaction) {
    try {
      transaction();
      ADD_FAILURE() << "a transaction over a broken " << line << " line went through";
    } catch (const LinkError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(names), std::string::npos) << m;
      EXPECT_NE(m.find("failed on all 8 attempts"), std::string::npos) << m;
      std::printf("[ crc ] %s broken: %s\n", line, m.c_str());
    }
  };
  master.set_flips(BitFlips{0.0, 0.0, 7, /*mosi_one_per_frame=*/true});
  expect_link_error("MOSI", "write32 of 1 word at address 0x01C003", [&] { port.write(a, 0x4567u); });
  master.set_flips(BitFlips{0.0, 0.2, 8});
  expect_link_error("MISO", "read16 of 4 words at address 0x02C000",
                    [&] { (void)link.read16(address(hls::kRegionTheta, 0), 4); });
  master.set_flips(BitFlips{});
  link.poll();
  EXPECT_EQ(link.write_counter(), seq) << "no attempt of the write was applied";
  EXPECT_EQ(port.read(a), 0x0123u);
}
}  // namespace
}  // namespace lockworm::fpga
