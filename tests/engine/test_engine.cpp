// The RTL engine (Verilator) against its HLS twin, bit for bit: random
// networks from 1 neuron to full capacity with every format's extremes, the
// cycle formula on every step, the host port's access rules, and
// X-robustness under Verilator's three reset policies; at the default
// formats and again at V Q7.6 / K Q1.10, the second model built
// (-GVFrac=6 -GKFrac=10), where every field sits at other bit positions.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/backend.hpp"
#include "engine/rtl_host_port.hpp"
#include "hls/random_image.hpp"
#include "neural/circuits.hpp"

namespace lockworm {
namespace {

using hls::address;

constexpr hls::Formats kNarrow{6, 10};

struct Case {
  const char* name;
  hls::RandomSpec spec;
  int steps;
  uint64_t seed;
};

void expect_equivalent(const Case& c, const engine::RtlOptions& rtl_options = {},
                       const hls::Formats& formats = hls::kDefaultFormats) {
  std::mt19937_64 rng(c.seed);
  auto config = std::make_unique<hls::EngineConfig>();
  auto state = std::make_unique<hls::EngineState>();
  hls::random_engine(rng, c.spec, *config, *state, formats);
  hls::HlsHostPort golden(formats);
  engine::RtlHostPort rtl(rtl_options, formats);
  hls::load(golden, formats, *config, *state);
  hls::load(rtl, formats, *config, *state);
  const uint32_t formula = hls::step_cycles(*config);
  for (int step = 0; step < c.steps; ++step) {
    for (const auto& [addr, data] : hls::random_inputs(rng, c.spec.neurons, c.spec.extreme_fraction, formats)) {
      golden.write(addr, data);
      rtl.write(addr, data);
    }
    EXPECT_EQ(golden.step(), formula);
    ASSERT_EQ(rtl.step(), formula) << c.name << ": cycles at step " << step;
    const auto want = hls::read_outputs(golden, c.spec.neurons, c.spec.muscles);
    const auto got = hls::read_outputs(rtl, c.spec.neurons, c.spec.muscles);
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t i = 0; i < want.size(); ++i)
      ASSERT_EQ(got[i], want[i]) << c.name << ": output word " << i << " at step " << step;
    // The closed loop reads V and theta as two back-to-back blocks
    // (engine/backend.cpp): the same words as one read each.
    std::vector<uint32_t> v(static_cast<std::size_t>(c.spec.neurons)), theta(static_cast<std::size_t>(c.spec.muscles));
    rtl.read_block(address(hls::kRegionV, 0), v);
    rtl.read_block(address(hls::kRegionTheta, 0), theta);
    for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(v[i], want[i]) << c.name << ": block V " << i;
    for (std::size_t m = 0; m < theta.size(); ++m)
      ASSERT_EQ(theta[m], want[v.size() + m]) << c.name << ": block theta " << m;
  }
}

const Case kCases[] = {
    {"one neuron, no entries", {1, 0, 0, 0, 0.1}, 20, 1},
    {"one neuron, self entries", {1, 5, 1, 2, 0.2}, 20, 2},
    {"small", {7, 40, 3, 9, 0.1}, 40, 3},
    {"saturating", {16, 300, 8, 40, 0.6}, 30, 4},
    {"medium", {100, 2000, 40, 200, 0.05}, 20, 5},
    {"motor-circuit sized", {80, 600, 95, 200, 0.02}, 30, 6},
};

TEST(EngineEquivalence, RandomNetworksMatchBitForBit) {
  for (const Case& c : kCases) expect_equivalent(c);
}

// The HLS port keeps its cycle count between steps and works it out again
// only after a write that moves it (the counts, a row end): a network
// loaded over another, then single row-end and count writes, must each
// give the new formula's count, as the RTL's busy counter does.
TEST(EngineEquivalence, StepCyclesFollowEveryWriteThatMovesThem) {
  std::mt19937_64 rng(21);
  hls::HlsHostPort golden;
  engine::RtlHostPort rtl;
  auto config = std::make_unique<hls::EngineConfig>();
  auto state = std::make_unique<hls::EngineState>();
  uint32_t last = 0;
  const auto step_both = [&](const char* what) {
    const uint32_t formula = hls::step_cycles(*config);
    EXPECT_NE(formula, last) << what << ": the change must move the count, or it tests nothing";
    last = formula;
    EXPECT_EQ(golden.step(), formula) << what;
    EXPECT_EQ(rtl.step(), formula) << what;
  };
  for (const hls::RandomSpec spec : {hls::RandomSpec{40, 300, 10, 30, 0.0}, hls::RandomSpec{90, 900, 30, 80, 0.0}}) {
    hls::random_engine(rng, spec, *config, *state);
    hls::load(golden, *config, *state);
    hls::load(rtl, *config, *state);
    step_both("after a load");
  }
  // One word written to both ports: the first value of `field` up from
  // its own that moves the count.
  const auto move = [&](auto& field, uint32_t addr, const char* what) {
    const auto was = field;
    for (int delta = 1; delta < 8 && hls::step_cycles(*config) == last; ++delta)
      field = static_cast<std::remove_reference_t<decltype(field)>>(was + delta);
    golden.write(addr, field);
    rtl.write(addr, field);
    step_both(what);
  };
  move(config->row_end[3], address(hls::kRegionRowEnd, 3), "a neuron's row end");
  move(config->muscle_row_end[2], address(hls::kRegionMRowEnd, 2), "a muscle's row end");
  move(config->n_neurons, address(hls::kRegionReg, hls::kRegNNeurons), "the neuron count");
  move(config->n_muscles, address(hls::kRegionReg, hls::kRegNMuscles), "the muscle count");
}

TEST(EngineEquivalence, FullCapacity) {
  const Case c{"capacity", {hls::kMaxNeurons, hls::kMaxEntries - 1000, hls::kMaxMuscles, 1000, 0.05}, 4, 7};
  expect_equivalent(c);
}

void many_seeds(const hls::Formats& formats, uint64_t first, uint64_t last) {
  for (uint64_t seed = first; seed < last; ++seed) {
    std::mt19937_64 pick(seed);
    const int n = std::uniform_int_distribution<int>(1, 40)(pick);
    const int e = std::uniform_int_distribution<int>(0, 200)(pick);
    const int m = std::uniform_int_distribution<int>(0, 12)(pick);
    const int me = std::uniform_int_distribution<int>(0, 30)(pick);
    expect_equivalent({"seeded", {n, e, m, m > 0 ? me : 0, 0.15}, 10, seed}, {}, formats);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(EngineEquivalence, ManySeeds) { many_seeds(hls::kDefaultFormats, 100, 140); }

// The same vectors under +verilator+rand+reset+0, +1 and +2 (and two seeds
// of the random policy): no output may depend on an unreset bit.
void x_robust(const hls::Formats& formats) {
  const Case c{"x-robust", {30, 400, 20, 60, 0.1}, 15, 11};
  for (int policy : {0, 1, 2}) {
    for (int seed : {1, 7}) {
      SCOPED_TRACE("rand_reset " + std::to_string(policy) + " seed " + std::to_string(seed));
      engine::RtlOptions options;
      options.rand_reset = policy;
      options.seed = seed;
      expect_equivalent(c, options, formats);
      if (::testing::Test::HasFatalFailure()) return;
      if (policy != 2) break;
    }
  }
}

TEST(EngineEquivalence, XRobustUnderAllResetPolicies) { x_robust(hls::kDefaultFormats); }

// Away from the defaults: the V Q7.6 / K Q1.10 model against the HLS kernel
// instantiated at the same formats.
TEST(EngineEquivalenceNarrow, RandomNetworksMatchBitForBit) {
  for (const Case& c : kCases) {
    expect_equivalent(c, {}, kNarrow);
    if (HasFatalFailure()) return;
  }
}

TEST(EngineEquivalenceNarrow, FullCapacity) {
  const Case c{"capacity", {hls::kMaxNeurons, hls::kMaxEntries - 1000, hls::kMaxMuscles, 1000, 0.05}, 3, 8};
  expect_equivalent(c, {}, kNarrow);
}

TEST(EngineEquivalenceNarrow, ManySeeds) { many_seeds(kNarrow, 200, 230); }

TEST(EngineEquivalenceNarrow, XRobustUnderAllResetPolicies) { x_robust(kNarrow); }

// A field keeps only the bits its format holds: all ones written, the
// field's own mask read back.
void expect_field_width(hls::HostPort& port, uint32_t addr, uint32_t stored) {
  port.write(addr, 0xFFFFFFFFu);
  EXPECT_EQ(port.read(addr), stored) << "address 0x" << std::hex << addr;
}

// The stored widths at V Q7.6 (14 bits) and K Q1.10 (12 bits), in both twins:
// each region keeps exactly its format's bits, the latch sits at bit 14, and
// an entry's index field starts at bit 12.
TEST(EngineHostPortNarrow, FieldWidthsFollowTheFormats) {
  engine::RtlHostPort rtl({}, kNarrow);
  hls::HlsHostPort golden(kNarrow);
  for (hls::HostPort* port : {static_cast<hls::HostPort*>(&rtl), static_cast<hls::HostPort*>(&golden)}) {
    expect_field_width(*port, address(hls::kRegionV, 3), 0x7FFFu);  // V[13:0] and the latch at bit 14
    expect_field_width(*port, address(hls::kRegionIExt, 3), 0x3FFFu);
    expect_field_width(*port, address(hls::kRegionKLeak, 3), 0xFFFu);
    expect_field_width(*port, address(hls::kRegionSigmoid, 3), 0xFFFu);
    expect_field_width(*port, address(hls::kRegionTheta, 3), 0xFFFu);
    expect_field_width(*port, address(hls::kRegionReg, hls::kRegEExc), 0x3FFFu);
    expect_field_width(*port, address(hls::kRegionReg, hls::kRegThetaMax), 0xFFFu);
    EXPECT_EQ(port->read(address(hls::kRegionReg, hls::kRegStatus)), 0u);
  }
  // One neuron with a single excitatory self-entry of weight 1.0 (1024) on a
  // table of 0.5 (512): S = 2^19, se = round(2^19 / 2^10) = 512 (0.5), and
  // with V = 0, E_exc = 64 mV (4096), k_leak = 0: acc = 512 * 4096 = 2^21,
  // V' = round(2^21 / 2^10) = 2048 = 32 mV. Hand-computed, for both twins.
  auto c = std::make_unique<hls::EngineConfig>();
  auto s = std::make_unique<hls::EngineState>();
  c->n_neurons = 1;
  c->e_exc = 64 << 6;
  for (int32_t& x : c->sigmoid) x = 512;
  c->entry[0] = hls::make_entry(kNarrow, hls::kKindExc, 0, 1024);
  EXPECT_EQ(c->entry[0], (0u << 30) | (0u << 12) | 1024u);
  c->row_end[0] = 1;
  for (hls::HostPort* port : {static_cast<hls::HostPort*>(&rtl), static_cast<hls::HostPort*>(&golden)}) {
    hls::load(*port, kNarrow, *c, *s);
    port->step();
    EXPECT_EQ(port->read(address(hls::kRegionV, 0)), 2048u);
  }
}

TEST(EngineHostPortNarrow, UnbuiltFormatsAreRefused) {
  EXPECT_EQ(engine::RtlHostPort::built_formats().front(), hls::kDefaultFormats);
  try {
    engine::RtlHostPort rtl({}, hls::Formats{4, 8});
    ADD_FAILURE() << "an rtl port at V Q7.4 / K Q1.8 was built";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("V Q7.4 / K Q1.8"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("V Q7.6 / K Q1.10"), std::string::npos) << e.what();
  }
  EXPECT_THROW(hls::HlsHostPort(hls::Formats{3, 14}), std::invalid_argument);
  EXPECT_THROW(hls::HlsHostPort(hls::Formats{8, 20}), std::invalid_argument);
}

TEST(EngineHostPort, IdentityCapacitiesAndAccessErrors) {
  engine::RtlHostPort rtl;
  hls::HlsHostPort golden;
  for (hls::HostPort* port : {static_cast<hls::HostPort*>(&rtl), static_cast<hls::HostPort*>(&golden)}) {
    EXPECT_EQ(port->read(address(hls::kRegionReg, hls::kRegId)), hls::kIdValue);
    EXPECT_EQ(port->read(address(hls::kRegionReg, hls::kRegMaxNeurons)), uint32_t(hls::kMaxNeurons));
    EXPECT_EQ(port->read(address(hls::kRegionReg, hls::kRegMaxEntries)), uint32_t(hls::kMaxEntries));
    EXPECT_EQ(port->read(address(hls::kRegionReg, hls::kRegMaxMuscles)), uint32_t(hls::kMaxMuscles));
    EXPECT_EQ(port->read(address(hls::kRegionReg, hls::kRegStatus)), 0u);
    // Past a region's depth: ignored, read as zero, sticky error until cleared.
    port->write(address(hls::kRegionTheta, hls::kMaxMuscles), 5);
    EXPECT_EQ(port->read(address(hls::kRegionReg, hls::kRegStatus)), hls::kStatusAccessError);
    EXPECT_EQ(port->read(address(hls::kRegionSigmoid, hls::kSigmoidSize)), 0u);
    EXPECT_EQ(port->read(address(13, 0)), 0u);
    port->write(address(hls::kRegionReg, hls::kRegStatus), hls::kStatusAccessError);
    EXPECT_EQ(port->read(address(hls::kRegionReg, hls::kRegStatus)), 0u);
    // Field widths: what is stored is what the formats hold.
    expect_field_width(*port, address(hls::kRegionRowEnd, 3), 0x7FFFu);
    expect_field_width(*port, address(hls::kRegionV, 3), 0x1FFFFu);
    port->write(address(hls::kRegionReg, hls::kRegNNeurons), 0xFFFFu);
    EXPECT_EQ(port->read(address(hls::kRegionReg, hls::kRegNNeurons)), 0x3FFu);
    port->write(address(hls::kRegionReg, hls::kRegNNeurons), 0);
    // An empty engine still steps, in the formula's constant cycles.
    EXPECT_EQ(port->step(), hls::kStepOverheadCycles);
    EXPECT_EQ(port->read(address(hls::kRegionReg, hls::kRegStatus)), hls::kStatusDone);
    EXPECT_EQ(port->read(address(hls::kRegionReg, hls::kRegSteps)), 1u);
  }
}

// A block read is one bus read per word, each one clock cycle, whether it
// runs inside the model or (with a waveform) one read() at a time; past a
// region's end it reads zeros and raises the access error like read().
TEST(EngineHostPort, BlockReadsAreOneBusReadPerWord) {
  const auto path = std::filesystem::temp_directory_path() / "lockworm_test_block_read.fst";
  engine::RtlOptions traced;
  traced.trace_fst = path.string();
  engine::RtlHostPort fast, slow(traced);
  for (engine::RtlHostPort* rtl : {&fast, &slow}) {
    for (uint32_t i = 0; i < 4; ++i) rtl->write(address(hls::kRegionTheta, hls::kMaxMuscles - 4 + i), 0x100u + i);
    std::vector<uint32_t> words(6, 0xDEADu);
    const uint64_t before = rtl->cycles();
    rtl->read_block(address(hls::kRegionTheta, hls::kMaxMuscles - 4), words);
    EXPECT_EQ(rtl->cycles() - before, words.size());
    EXPECT_EQ(words, (std::vector<uint32_t>{0x100u, 0x101u, 0x102u, 0x103u, 0u, 0u}));
    EXPECT_EQ(rtl->read(address(hls::kRegionReg, hls::kRegStatus)), hls::kStatusAccessError);
  }
  std::filesystem::remove(path);
}

// The backend reads theta back after every step and V only when it is asked
// for (engine/backend.cpp): a worm observed every seventh step, and saved
// between, reads the same words as one observed every step (and as hls),
// and its port did one bus read fewer per neuron for each step nobody
// observed.
TEST(EngineHostPort, VIsReadBackWhenItIsAskedFor) {
  const neural::Circuit circuit = neural::motor_circuit();
  const double dt = 1e-3;
  auto* every_port = new engine::RtlHostPort();
  auto* seventh_port = new engine::RtlHostPort();
  engine::FixedPointBackend every("rtl", std::unique_ptr<hls::HostPort>(every_port), circuit.network, dt);
  engine::FixedPointBackend seventh("rtl", std::unique_ptr<hls::HostPort>(seventh_port), circuit.network, dt);
  engine::FixedPointBackend golden("hls", std::make_unique<hls::HlsHostPort>(), circuit.network, dt);
  const int n = golden.neuron_count();
  const uint64_t start_every = every_port->cycles(), start_seventh = seventh_port->cycles();
  int unobserved = 0;
  for (int step = 1; step <= 70; ++step) {
    for (int i = 0; i < n; ++i) {
      const double drive = 30.0 * std::sin(0.07 * step + i);
      for (engine::FixedPointBackend* b : {&every, &seventh, &golden}) b->set_drive(i, drive);
    }
    for (engine::FixedPointBackend* b : {&every, &seventh, &golden}) b->step();
    for (int m = 0; m < golden.muscle_count(); ++m) ASSERT_EQ(seventh.theta(m), golden.theta(m)) << "muscle " << m;
    for (int i = 0; i < n; ++i) ASSERT_EQ(every.potential_mV(i), golden.potential_mV(i)) << "neuron " << i;
    if (step % 7 != 0) {
      ++unobserved;
      continue;
    }
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(seventh.potential_mV(i), golden.potential_mV(i)) << "neuron " << i << " step " << step;
      ASSERT_EQ(seventh.latched(i), golden.latched(i)) << "neuron " << i << " step " << step;
    }
  }
  // A snapshot right after a step reads V itself (both worms, here).
  for (engine::FixedPointBackend* b : {&every, &seventh, &golden}) b->step();
  EXPECT_EQ(seventh.snapshot().integers, every.snapshot().integers);
  EXPECT_EQ((every_port->cycles() - start_every) - (seventh_port->cycles() - start_seventh),
            static_cast<uint64_t>(unobserved) * static_cast<uint64_t>(n));
}

// Tracing is observation only: the same vectors with an FST waveform give the
// same outputs, and the file holds the run.
TEST(EngineEquivalence, FstTraceDoesNotChangeResults) {
  const auto path = std::filesystem::temp_directory_path() / "lockworm_test_engine.fst";
  std::filesystem::remove(path);
  engine::RtlOptions options;
  options.trace_fst = path.string();
  expect_equivalent({"traced", {12, 80, 4, 10, 0.1}, 5, 31}, options);
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_GT(std::filesystem::file_size(path), 1000u);
  std::filesystem::remove(path);
}

// Comparisons exactly at their thresholds, which random values rarely hit:
// the bistable latch at V == on and V == off, and theta clamped from -1 LSB.
TEST(EngineEquivalence, ThresholdBoundaries) {
  auto c = std::make_unique<hls::EngineConfig>();
  auto s = std::make_unique<hls::EngineState>();
  c->n_neurons = 3;
  c->n_muscles = 1;
  for (int i = 0; i < 3; ++i) c->type[i] = 1;
  c->type[2] = 0;
  // Leak gain 0 and no inputs: V stays where it is.
  s->v[0] = 1000, c->v_on[0] = 1000, c->v_off[0] = -1000, s->on[0] = 0;  // must switch on
  s->v[1] = -1000, c->v_on[1] = 1000, c->v_off[1] = -1000, s->on[1] = 1; // must switch off
  for (int i = 0; i < hls::kSigmoidSize; ++i) c->sigmoid[i] = hls::kKOne;
  c->row_end[0] = c->row_end[1] = c->row_end[2] = 0;
  c->entry[0] = hls::make_entry(hls::kKindExc, 2, -1);  // drive = round(-1 * 1.0) = -1 LSB
  c->muscle_row_end[0] = 1;
  c->muscle_alpha = hls::kKOne;
  c->theta_max = 100;
  s->theta[0] = 0;
  hls::HlsHostPort golden;
  engine::RtlHostPort rtl;
  hls::load(golden, *c, *s);
  hls::load(rtl, *c, *s);
  golden.step();
  rtl.step();
  for (hls::HostPort* port : {static_cast<hls::HostPort*>(&rtl), static_cast<hls::HostPort*>(&golden)}) {
    EXPECT_EQ(port->read(address(hls::kRegionV, 0)), (1u << 16) | 1000u);
    EXPECT_EQ(port->read(address(hls::kRegionV, 1)), static_cast<uint16_t>(-1000));
    EXPECT_EQ(port->read(address(hls::kRegionTheta, 0)), 0u);
  }
}

// A row's sums are exact and saturate once, when the row is complete: five
// entries of +1.953 and five of -1.953 from a latched-on neuron sum to 0,
// although the first five alone (9.77) are past S's +8. Under the first
// engine's rule (saturate after every entry) the same row gave a drive of
// -1.766. Hand-computed: neuron 1 (no leak, no other input) keeps its V;
// the muscle's theta relaxes towards a drive of 0 by alpha = 0.1 of its
// 0.5 (8192 - round(1638 * 8192 / 2^14) = 8192 - 819 = 7373, against 4916
// under the old rule). Cycles: the empty row and the two rows of 10 entries
// (5 pairs and a marker each) and the overhead, 1 + 6 + 6 + 24.
TEST(EngineEquivalence, RowSumsSaturateOnceWhenTheRowIsComplete) {
  auto c = std::make_unique<hls::EngineConfig>();
  auto s = std::make_unique<hls::EngineState>();
  c->n_neurons = 2;
  c->n_muscles = 1;
  c->type[0] = 1;  // latched on and held there: V 0 between thresholds far away
  s->v[0] = 0, s->on[0] = 1, c->v_on[0] = 30000, c->v_off[0] = -30000;
  c->type[1] = 0;
  s->v[1] = -35 * 256;  // -35 mV
  c->e_exc = 0;
  c->e_inh = -70 * 256;
  constexpr int32_t kW = 32000;  // 1.953 in Q1.14
  for (int k = 0; k < 10; ++k) {
    c->entry[k] = hls::make_entry(hls::kKindExc, 0, k < 5 ? kW : -kW);
    c->entry[10 + k] = hls::make_entry(hls::kKindExc, 0, k < 5 ? kW : -kW);
  }
  c->row_end[0] = 0;
  c->row_end[1] = 10;
  c->muscle_row_end[0] = 20;
  c->muscle_alpha = 1638;  // 0.1
  c->theta_max = hls::kKOne;
  s->theta[0] = 8192;  // 0.5
  hls::HlsHostPort golden;
  engine::RtlHostPort rtl;
  hls::load(golden, *c, *s);
  hls::load(rtl, *c, *s);
  for (hls::HostPort* port : {static_cast<hls::HostPort*>(&rtl), static_cast<hls::HostPort*>(&golden)}) {
    EXPECT_EQ(port->step(), 1u + 6 + 6 + 24);
    EXPECT_EQ(port->read(address(hls::kRegionV, 1)), static_cast<uint16_t>(-35 * 256));
    EXPECT_EQ(port->read(address(hls::kRegionTheta, 0)), 7373u);
  }
}

// A hung engine (fault injection: done never rises) ends the step with an
// error that names the step, never a hang of the host.
TEST(EngineHostPort, HangFaultIsReportedNotWaitedFor) {
  engine::RtlOptions options;
  options.cycle_budget = 5000;
  engine::RtlHostPort rtl(options);
  hls::HlsHostPort golden;
  for (hls::HostPort* port : {static_cast<hls::HostPort*>(&rtl), static_cast<hls::HostPort*>(&golden)}) {
    EXPECT_EQ(port->step(), hls::kStepOverheadCycles);
    port->arm_hang_fault();
    try {
      port->step();
      ADD_FAILURE() << "a hung step returned";
    } catch (const hls::EngineHangError& e) {
      EXPECT_NE(std::string(e.what()).find("step 2"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(rtl.read(address(hls::kRegionReg, hls::kRegStatus)) & hls::kStatusBusy, hls::kStatusBusy);
}

// Neuron and muscle counts above capacity clamp to it, in both twins.
TEST(EngineHostPort, OversizedCountsClamp) {
  std::mt19937_64 rng(21);
  auto config = std::make_unique<hls::EngineConfig>();
  auto state = std::make_unique<hls::EngineState>();
  hls::random_engine(rng, {hls::kMaxNeurons, 64, 2, 4, 0.0}, *config, *state);
  hls::HlsHostPort golden;
  engine::RtlHostPort rtl;
  hls::load(golden, *config, *state);
  hls::load(rtl, *config, *state);
  for (hls::HostPort* port : {static_cast<hls::HostPort*>(&rtl), static_cast<hls::HostPort*>(&golden)}) {
    port->write(address(hls::kRegionReg, hls::kRegNNeurons), 1000);
    port->write(address(hls::kRegionReg, hls::kRegNMuscles), 255);
  }
  const uint32_t c1 = rtl.step();
  EXPECT_EQ(c1, golden.step());
  EXPECT_EQ(hls::read_outputs(rtl, hls::kMaxNeurons, 2), hls::read_outputs(golden, hls::kMaxNeurons, 2));
}

}  // namespace
}  // namespace lockworm
