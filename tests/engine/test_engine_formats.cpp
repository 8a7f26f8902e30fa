// The engine's fixed-point widths as a parameter (issue 7's trade-off axis):
// quantisation of known values at other widths against hand-computed words,
// the kernel at the widths without an RTL model against a hand-computed
// recurrence, the backend factory's rules, the rtl and hls backends bit for
// bit at V Q7.6 / K Q1.10 through the whole compile-load-encode path, and
// the scene key driver.engine_formats with its error paths.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/factory.hpp"
#include "neural/circuits.hpp"
#include "run/run.hpp"
#include "scene/scene.hpp"
#include "tests/neural/single_neuron.hpp"

namespace lockworm {
namespace {

namespace fs = std::filesystem;
using hls::Formats;
using neural::compile;

constexpr Formats kNarrow{6, 10};

// ---- the formats themselves ----

TEST(EngineFormats, DerivedWidthsAndDefaults) {
  EXPECT_EQ(hls::kDefaultFormats.v_width(), 16);
  EXPECT_EQ(hls::kDefaultFormats.k_width(), 16);
  EXPECT_EQ(hls::kDefaultFormats.s_width(), 32);
  EXPECT_EQ(hls::kDefaultFormats.p_width(), 32);
  constexpr Formats narrow{4, 8};
  EXPECT_EQ(narrow.v_width(), 12);  // Q7.4
  EXPECT_EQ(narrow.k_width(), 10);  // Q1.8
  EXPECT_EQ(narrow.s_width(), 20);  // Q3.16
  EXPECT_EQ(narrow.p_width(), 22);  // Q9.12
  constexpr Formats wide{12, 19};
  EXPECT_EQ(wide.v_width(), 20);
  EXPECT_EQ(wide.k_width(), 21);  // + 9 index bits = 30: just below the kind bits
  EXPECT_EQ(wide.s_width(), 42);
  EXPECT_EQ(wide.p_width(), 41);
  EXPECT_TRUE(hls::formats_allowed({4, 8}));
  EXPECT_TRUE(hls::formats_allowed({12, 19}));
  EXPECT_FALSE(hls::formats_allowed({3, 14}));
  EXPECT_FALSE(hls::formats_allowed({13, 14}));
  EXPECT_FALSE(hls::formats_allowed({8, 7}));
  EXPECT_FALSE(hls::formats_allowed({8, 20}));
  EXPECT_EQ(hls::format_name({6, 10}), "V Q7.6 / K Q1.10");
}

TEST(EngineFormats, EntryLayoutMovesWithTheWeightWidth) {
  // Defaults: [15:0] weight, [24:16] index, [31:30] kind, as always.
  EXPECT_EQ(hls::make_entry(hls::kKindGap, 511, -3), 0x80000000u | (511u << 16) | 0xFFFDu);
  // K Q1.8 (10 bits): index at [18:10].
  EXPECT_EQ(hls::make_entry({4, 8}, hls::kKindInh, 5, -1), 0x40000000u | (5u << 10) | 0x3FFu);
  // K Q1.19 (21 bits): index at [29:21], the highest it can go.
  const uint32_t e = hls::make_entry({12, 19}, hls::kKindGap, 511, -(1 << 20));
  EXPECT_EQ(e, 0x80000000u | (511u << 21) | 0x100000u);
  EXPECT_EQ(hls::entry_kind(e), hls::kKindGap);
  EXPECT_EQ(hls::entry_index({12, 19}, e), 511);
  EXPECT_EQ(hls::entry_weight({12, 19}, e), -(1 << 20));
  // The activation-table index is the top 8 bits of V at every width: 1 mV bins.
  EXPECT_EQ(hls::sigmoid_index({4, 8}, 5 * 16 + 3), 133);      // 5.19 mV
  EXPECT_EQ(hls::sigmoid_index({12, 19}, -1), 127);           // just below 0 mV
  EXPECT_EQ(hls::sigmoid_index({12, 19}, -128 * 4096), 0);
}

// ---- quantisation of known values ----

TEST(EngineFormats, QuantisationOfKnownValues) {
  // -35 mV: Q7.4 -560, Q7.6 -2240, Q7.12 -143360.
  EXPECT_EQ(neural::to_v(-35.0, {4, 8}), -560);
  EXPECT_EQ(neural::to_v(-35.0, kNarrow), -2240);
  EXPECT_EQ(neural::to_v(-35.0, {12, 18}), -143360);
  // 0.1: Q1.8 round(25.6) = 26, Q1.10 round(102.4) = 102, Q1.18 round(26214.4) = 26214.
  EXPECT_EQ(neural::to_k(0.1, {4, 8}), 26);
  EXPECT_EQ(neural::to_k(0.1, kNarrow), 102);
  EXPECT_EQ(neural::to_k(0.1, {12, 18}), 26214);
  // Saturation at each width's rails, never wrap-around.
  EXPECT_EQ(neural::to_v(500.0, {4, 8}), 2047);
  EXPECT_EQ(neural::to_k(-5.0, {4, 8}), -512);
  EXPECT_DOUBLE_EQ(neural::from_v(-560, {4, 8}), -35.0);
  EXPECT_DOUBLE_EQ(neural::from_k(26, {4, 8}), 26.0 / 256.0);
}

neural::Network two_neurons(double synapse_nS) {
  neural::Network net = test::single_neuron(1.0, 0.1, -35.0);
  net.neurons.push_back({"B", neural::NeuronModel::graded, 1.0, 0.1, -50.0});
  net.chemical.push_back({0, 1, neural::SynapseClass::excitatory, synapse_nS});
  return net;
}

TEST(EngineFormats, CompilerWritesTheWordsOfTheFormats) {
  // dt 1 ms, C 1 pF: leak 0.1 nS -> gain 0.1; synapse 0.003 nS -> gain 0.003.
  const neural::Network net = two_neurons(0.003);
  const auto img = compile(net, 1e-3, {4, 8});
  EXPECT_EQ(img.formats, (Formats{4, 8}));
  EXPECT_EQ(img.config->k_leak[0], 26);
  EXPECT_EQ(img.config->e_leak[0], -560);
  EXPECT_EQ(img.config->e_leak[1], -800);
  EXPECT_EQ(img.state->v[1], -800);
  EXPECT_EQ(img.config->e_inh, -70 * 16);
  // 0.003 * 256 = 0.768 rounds to 1; the entry packs it at the Q1.8 layout.
  EXPECT_EQ(img.config->entry[0], hls::make_entry({4, 8}, hls::kKindExc, 0, 1));
  EXPECT_EQ(img.config->entry[0], (0u << 10) | 1u);
  // The table: s(V) at the centre of the bin [-35, -34) mV, a logistic of
  // slope 8 mV, is 1 / (1 + exp(-0.5 / 8)) = 0.515620 -> round(132.0) = 132 in Q1.8.
  EXPECT_EQ(img.config->sigmoid[128 - 35], 132);
  // At the defaults the same network compiles to the words it always did.
  const auto def = compile(net, 1e-3);
  EXPECT_EQ(def.config->k_leak[0], 1638);
  EXPECT_EQ(def.config->e_leak[0], -35 * 256);
  EXPECT_EQ(def.config->entry[0], hls::make_entry(hls::kKindExc, 0, 49));  // 0.003 * 16384 = 49.15
}

TEST(EngineFormats, AWeightThatRoundsToZeroIsLegal) {
  // 0.001 nS -> gain 0.001: below half an LSB of Q1.8 (1/512), so it becomes 0.
  const auto img = compile(two_neurons(0.001), 1e-3, {4, 8});
  EXPECT_EQ(hls::entry_weight({4, 8}, img.config->entry[0]), 0);
  EXPECT_EQ(hls::entry_index({4, 8}, img.config->entry[0]), 0);
  // At Q1.14 it is 16 LSB.
  EXPECT_EQ(hls::entry_weight(compile(two_neurons(0.001), 1e-3).config->entry[0]), 16);
}

TEST(EngineFormats, OutOfFormatErrorsNameTheFormatsInUse) {
  neural::Network net = test::single_neuron(1.0, 0.1, -200.0);
  try {
    compile(net, 1e-3, {4, 8});
    ADD_FAILURE() << "-200 mV compiled";
  } catch (const neural::NetworkError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("rest_mV = -200"), std::string::npos) << what;
    EXPECT_NE(what.find("V format (Q7.4)"), std::string::npos) << what;
    EXPECT_NE(what.find("-128 .. 127.938 mV"), std::string::npos) << what;  // (2^11 - 1) / 16
  }
  net = test::single_neuron(1.0, 2.5, -35.0);  // leak gain 2.5 at dt 1 ms
  try {
    compile(net, 1e-3, {12, 18});
    ADD_FAILURE() << "a gain of 2.5 compiled";
  } catch (const neural::NetworkError& e) {
    EXPECT_NE(std::string(e.what()).find("K format (Q1.18)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(compile(net, 1e-3, {2, 14}), neural::NetworkError);
}

// ---- the kernel at widths without an RTL model ----

// One leaky neuron, no entries: V' = V + round((kL (EL - V + I)) / 2^k), the
// recurrence docs/neural-engine.md specifies, computed here in plain integers
// (no saturation is reached) and compared with the kernel at every corner of
// the allowed range and in between.
TEST(EngineFormats, LeakRecurrenceMatchesHandComputationAtEveryCorner) {
  for (const Formats f : {Formats{4, 8}, Formats{4, 19}, Formats{12, 8}, Formats{12, 19}, Formats{10, 16}}) {
    auto c = std::make_unique<hls::EngineConfig>();
    auto s = std::make_unique<hls::EngineState>();
    c->n_neurons = 1;
    c->k_leak[0] = neural::to_k(0.1, f);
    c->e_leak[0] = neural::to_v(-60.0, f);
    s->v[0] = neural::to_v(10.0, f);
    s->i_ext[0] = neural::to_v(5.0, f);
    int64_t v = s->v[0];
    for (int step = 0; step < 100; ++step) {
      const int64_t acc = int64_t{c->k_leak[0]} * (c->e_leak[0] - v + s->i_ext[0]);
      v += (acc + (int64_t{1} << (f.k_frac - 1))) >> f.k_frac;
      hls::engine_step(f, *c, *s);
      ASSERT_EQ(s->v[0], v) << hls::format_name(f) << " step " << step;
    }
    EXPECT_NEAR(neural::from_v(s->v[0], f), -55.0, 0.6) << hls::format_name(f);
  }
}

// ---- the backend factory ----

TEST(EngineFormatsBackends, FactoryRules) {
  const neural::Network net = test::single_neuron(1.0, 0.1, -35.0);
  const auto hls = engine::make_backend("hls", net, 1e-3, kNarrow);
  EXPECT_EQ(hls->name(), "hls");
  EXPECT_EQ(dynamic_cast<engine::FixedPointBackend&>(*hls).formats(), kNarrow);
  EXPECT_EQ(dynamic_cast<engine::FixedPointBackend&>(*engine::make_backend("hls", net, 1e-3)).formats(),
            hls::kDefaultFormats);
  // rtl: the defaults only.
  EXPECT_NO_THROW(engine::make_backend("rtl", net, 1e-3, hls::kDefaultFormats));
  try {
    engine::make_backend("rtl", net, 1e-3, kNarrow);
    ADD_FAILURE() << "rtl at V Q7.6 / K Q1.10 was built";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the rtl backend is built at V Q7.8 / K Q1.14; other widths run on the hls "
                                         "backend"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(engine::make_backend("float", net, 1e-3, hls::kDefaultFormats), std::invalid_argument);
  EXPECT_THROW(engine::make_backend("hls", net, 1e-3, Formats{8, 20}), std::invalid_argument);
  EXPECT_THROW(engine::make_backend("gpu", net, 1e-3, kNarrow), std::invalid_argument);
}

// The motor circuit on the hls backend at V Q7.6 / K Q1.10 and on the RTL
// model built at those formats, behind the same FixedPointBackend: the
// compiled image, the loaded words, the encoded drive and the decoded
// outputs agree bit for bit every step.
TEST(EngineFormatsBackends, RtlAndHlsBackendsAgreeAtNarrowFormats) {
  const neural::Circuit circuit = neural::motor_circuit();
  const double dt = 1e-3;
  const auto hls = engine::make_backend("hls", circuit.network, dt, kNarrow);
  engine::FixedPointBackend rtl("rtl", std::make_unique<engine::RtlHostPort>(engine::RtlOptions{}, kNarrow),
                                circuit.network, dt, kNarrow);
  const int n = hls->neuron_count();
  for (int step = 0; step < 200; ++step) {
    for (int i = 0; i < n; ++i) {
      const double drive = 40.0 * std::sin(0.05 * step + i) + (step % 50 == 0 ? 300.0 : 0.0);  // some saturate
      hls->set_drive(i, drive);
      rtl.set_drive(i, drive);
    }
    hls->step();
    rtl.step();
    ASSERT_EQ(rtl.last_step_cycles(), hls->last_step_cycles());
    for (int i = 0; i < n; ++i) {
      ASSERT_EQ(rtl.potential_mV(i), hls->potential_mV(i)) << "neuron " << i << " step " << step;
      ASSERT_EQ(rtl.latched(i), hls->latched(i)) << "neuron " << i << " step " << step;
    }
    for (int m = 0; m < hls->muscle_count(); ++m) ASSERT_EQ(rtl.theta(m), hls->theta(m)) << "muscle " << m;
  }
  EXPECT_EQ(rtl.saturations(), hls->saturations());
  EXPECT_GT(hls->saturations(), 0);
}

// ---- the scene key ----

scene::Scene scene_with(const std::string& backend, const std::string& formats_json) {
  return scene::parse_scene(nlohmann::json::parse(R"({
    "worm": {"rings": 13, "lying_on": "left"},
    "driver": {"type": "neural", "backend": ")" + backend + R"(", "engine_formats": )" + formats_json + R"(},
    "run": {"duration_s": 0.02, "trajectory_every": 5}})"),
                             "formats.json");
}

std::string scene_error(const std::string& backend, const std::string& formats_json) {
  try {
    scene_with(backend, formats_json);
  } catch (const scene::SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(EngineFormatsScene, KeyIsReadAndResolved) {
  const scene::Scene s = scene_with("hls", R"({"v_frac_bits": 6, "k_frac_bits": 10})");
  ASSERT_TRUE(s.neural.engine_formats.has_value());
  EXPECT_EQ(*s.neural.engine_formats, kNarrow);
  EXPECT_EQ(s.resolved["driver"]["engine_formats"], nlohmann::json::parse(R"({"v_frac_bits": 6, "k_frac_bits": 10})"));
  // A missing member takes its default; an absent key leaves the formats unset.
  EXPECT_EQ(*scene_with("hls", R"({"k_frac_bits": 9})").neural.engine_formats, (Formats{8, 9}));
  const scene::Scene plain = scene::parse_scene(
      nlohmann::json::parse(R"({"worm": {"rings": 13}, "driver": {"type": "neural", "backend": "hls"}})"), "p.json");
  EXPECT_FALSE(plain.neural.engine_formats.has_value());
  EXPECT_FALSE(plain.resolved["driver"].contains("engine_formats"));
  // rtl at its own formats is fine.
  EXPECT_EQ(*scene_with("rtl", R"({"v_frac_bits": 8, "k_frac_bits": 14})").neural.engine_formats,
            hls::kDefaultFormats);
}

TEST(EngineFormatsScene, ErrorsNameTheKeyAndTheAllowedRange) {
  std::string e = scene_error("hls", R"({"v_frac_bits": 13})");
  EXPECT_NE(e.find("formats.json: driver.engine_formats.v_frac_bits: 13 is out of range; allowed: an integer 4..12"),
            std::string::npos)
      << e;
  e = scene_error("hls", R"({"k_frac_bits": 7})");
  EXPECT_NE(e.find("driver.engine_formats.k_frac_bits: 7 is out of range; allowed: an integer 8..19"),
            std::string::npos)
      << e;
  e = scene_error("hls", R"({"k_frac_bits": 10.5})");
  EXPECT_NE(e.find("driver.engine_formats.k_frac_bits: must be an integer 8..19"), std::string::npos) << e;
  e = scene_error("hls", R"({"v_frac": 6})");
  EXPECT_NE(e.find("driver.engine_formats.v_frac: unknown key"), std::string::npos) << e;
  e = scene_error("hls", "6");
  EXPECT_NE(e.find("driver.engine_formats: must be a JSON object"), std::string::npos) << e;
  e = scene_error("rtl", R"({"v_frac_bits": 6, "k_frac_bits": 10})");
  EXPECT_NE(e.find("formats.json: driver.engine_formats: the rtl backend is built at V Q7.8 / K Q1.14; other widths "
                   "run on the hls backend"),
            std::string::npos)
      << e;
  e = scene_error("float", R"({"v_frac_bits": 8, "k_frac_bits": 14})");
  EXPECT_NE(e.find("driver.engine_formats: the float backend"), std::string::npos) << e;
}

// A short run on the hls backend at other formats writes them into the
// resolved scene; --backend float on such a scene is refused up front.
TEST(EngineFormatsScene, RunRecordsTheFormats) {
  const scene::Scene s = scene_with("hls", R"({"v_frac_bits": 4, "k_frac_bits": 8})");
  const fs::path out = fs::temp_directory_path() / "lockworm_test_engine_formats_run";
  fs::remove_all(out);
  run::run_scene(s, out);
  std::ifstream in(out / "scene.resolved.json");
  ASSERT_TRUE(in) << out;
  const nlohmann::json resolved = nlohmann::json::parse(in);
  EXPECT_EQ(resolved["driver"]["engine_formats"]["v_frac_bits"], 4);
  EXPECT_EQ(resolved["driver"]["engine_formats"]["k_frac_bits"], 8);
  fs::remove_all(out);
  run::RunOptions options;
  options.backend = "float";
  try {
    run::run_scene(s, out, options);
    ADD_FAILURE() << "--backend float ran a scene with engine_formats";
  } catch (const scene::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("--backend float"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("driver.engine_formats"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace lockworm
