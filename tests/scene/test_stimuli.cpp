// Experiments' building blocks against hand-worked cases: ablation (names,
// classes, renumbering, errors), the touch schedule, the plate's fields, the
// senses' levels against their defining formulas, the reversal latency on
// synthetic tracks, and the scene keys that carry them.
#include <gtest/gtest.h>

#include <cmath>

#include "neural/circuits.hpp"
#include "bridge/closed_loop.hpp"
#include "engine/backend.hpp"
#include "scene/scene.hpp"
#include "scene/scene_model.hpp"
#include "stimuli/chemical.hpp"
#include "stimuli/temperature.hpp"
#include "stimuli/touch.hpp"
#include "analysis/responses.hpp"

namespace lockworm {

using namespace lockworm::scene;
using namespace lockworm::stimuli;
using namespace lockworm::analysis;

namespace {

using neural::Circuit;

int count_prefix(const neural::Network& net, const std::string& prefix) {
  int n = 0;
  for (const auto& neuron : net.neurons) n += neuron.name.rfind(prefix, 0) == 0;
  return n;
}

TEST(Ablate, ANameRemovesThatNeuronAndEverythingAttached) {
  Circuit c = neural::motor_circuit();
  const std::size_t neurons = c.network.neurons.size();
  const int avb = c.network.find("AVB");
  std::size_t avb_gaps = 0;
  for (const auto& g : c.network.gap) avb_gaps += g.a == avb || g.b == avb;
  const std::size_t gaps = c.network.gap.size();
  EXPECT_EQ(neural::ablate(c, {"AVB"}), std::vector<std::string>{"AVB"});
  EXPECT_EQ(c.network.neurons.size(), neurons - 1);
  EXPECT_EQ(c.network.find("AVB"), -1);
  EXPECT_EQ(c.network.gap.size(), gaps - avb_gaps);
  EXPECT_TRUE(c.forward_command.empty());
  // Every remaining reference points at a neuron that exists, by its new index.
  const int n = static_cast<int>(c.network.neurons.size());
  for (const auto& s : c.network.chemical) {
    EXPECT_LT(s.pre, n);
    EXPECT_LT(s.post, n);
  }
  for (const auto& g : c.network.gap) EXPECT_LT(std::max(g.a, g.b), n);
  ASSERT_EQ(c.backward_command.size(), 1u);
  EXPECT_EQ(c.network.neurons[static_cast<std::size_t>(c.backward_command[0])].name, "AVA");
  for (const auto& p : c.proprioceptors) EXPECT_LT(p.neuron, n);
}

TEST(Ablate, AClassRemovesItsMembersOnly) {
  Circuit c = neural::motor_circuit();
  ASSERT_EQ(count_prefix(c.network, "DB_u"), 12);
  const auto removed = neural::ablate(c, {"DB", "ALM"});
  EXPECT_EQ(removed.size(), 13u);
  EXPECT_EQ(count_prefix(c.network, "DB_u"), 0);
  EXPECT_EQ(count_prefix(c.network, "DD_u"), 12) << "DD is not in class DB";
  EXPECT_NE(c.network.find("AVM"), -1);
  for (const auto& t : c.sensors) EXPECT_NE(c.network.neurons[static_cast<std::size_t>(t.neuron)].name, "ALM");
}

TEST(Ablate, AnUnknownNameIsAnError) {
  Circuit c = neural::motor_circuit();
  try {
    neural::ablate(c, {"AVB", "XYZ"});
    FAIL() << "no error";
  } catch (const neural::NetworkError& e) {
    EXPECT_NE(std::string(e.what()).find("'XYZ'"), std::string::npos) << e.what();
  }
  // "AL" is no class: ALM continues with a letter that is not a side. ("AV"
  // no longer serves: anatomy::in_class reads AVD as class AV, side D.)
  EXPECT_THROW(neural::ablate(c, {"AL"}), neural::NetworkError);
}

// The exposure of a list of stimuli at time t (the nose plays no part in touch).
stimuli::Exposure touch_at(const stimuli::StimulusList& list, double t) { return stimuli::exposure(list, {t, 0.0, {}}); }

stimuli::StimulusList touches(std::initializer_list<stimuli::TouchStimulus> list) {
  stimuli::StimulusList out;
  for (const auto& t : list) out.push_back(std::make_shared<stimuli::TouchStimulus>(t));
  return out;
}

TEST(Touch, ForcesAddUpByHalfWhileActive) {
  using K = stimuli::TouchStimulus::Kind;
  const auto t = touches({{K::gentle, 1.0, 0.5, 0.1, 2.0}, {K::gentle, 1.2, 1.0, 0.3, 1.0}, {K::gentle, 1.0, 2.0, 0.9, 4.0}});
  EXPECT_EQ(touch_at(t, 0.99).gentle_anterior_uN, 0.0);
  EXPECT_EQ(touch_at(t, 1.0).gentle_anterior_uN, 2.0);
  EXPECT_EQ(touch_at(t, 1.3).gentle_anterior_uN, 3.0);
  EXPECT_EQ(touch_at(t, 1.5).gentle_anterior_uN, 1.0) << "the first touch ends at 1.5 (half-open)";
  EXPECT_EQ(touch_at(t, 1.5).gentle_posterior_uN, 4.0);
  EXPECT_EQ(touch_at(t, 3.0).gentle_posterior_uN, 0.0);
}

// Harsh touch reaches FLP/PVD only; a tap every gentle touch neuron.
TEST(Touch, HarshTouchAndTapReachTheirOwnSenses) {
  using K = stimuli::TouchStimulus::Kind;
  const auto t = touches({{K::harsh, 0.0, 1.0, 0.1, 100.0}, {K::harsh, 0.0, 1.0, 0.8, 50.0}, {K::tap, 0.5, 0.01, 0.0, 3.0}});
  const auto mechanical = [](double ga, double gp, double ha, double hp) {
    stimuli::Exposure e;
    e.gentle_anterior_uN = ga, e.gentle_posterior_uN = gp, e.harsh_anterior_uN = ha, e.harsh_posterior_uN = hp;
    return e;
  };
  const stimuli::Exposure harsh = touch_at(t, 0.2);
  EXPECT_EQ(harsh, mechanical(0.0, 0.0, 100.0, 50.0));
  const stimuli::Exposure tap = touch_at(t, 0.505);
  EXPECT_EQ(tap, mechanical(3.0, 3.0, 100.0, 50.0));
  EXPECT_EQ(touch_at(t, 0.52), harsh) << "the tap lasts 10 ms";
}

// The plate's fields against their formulas at chosen points.
TEST(Environment, ProfilesMatchTheirFormulas) {
  stimuli::ChemicalSource g;
  g.at = {1e-3, 0.0};
  g.peak_mM = 2.0;
  g.sigma_m = 1e-3;
  EXPECT_DOUBLE_EQ(g.concentration_mM({1e-3, 0.0}), 2.0);
  EXPECT_NEAR(g.concentration_mM({2e-3, 0.0}), 2.0 * std::exp(-0.5), 1e-15);
  EXPECT_NEAR(g.concentration_mM({1e-3, 2e-3}), 2.0 * std::exp(-2.0), 1e-15);
  stimuli::ChemicalSource d = g;
  d.profile = stimuli::ChemicalSource::Profile::diffusion;
  d.radius_m = 0.5e-3;
  EXPECT_EQ(d.concentration_mM({1e-3, 0.0}), 2.0) << "at the source itself";
  EXPECT_EQ(d.concentration_mM({1.4e-3, 0.0}), 2.0) << "inside its radius";
  EXPECT_NEAR(d.concentration_mM({3e-3, 0.0}), 2.0 * 0.25, 1e-15) << "1/r outside";
  d.repellent = true;
  const stimuli::StimulusList env{std::make_shared<stimuli::ChemicalSource>(g),
                                  std::make_shared<stimuli::ChemicalSource>(d)};
  EXPECT_DOUBLE_EQ(stimuli::exposure(env, {0.0, 0.0, {1e-3, 0.0}}).attractant_mM, 2.0);
  EXPECT_DOUBLE_EQ(stimuli::exposure(env, {0.0, 0.0, {3e-3, 0.0}}).repellent_mM, 0.5);
  stimuli::ThermalGradient th;
  th.at = {1e-3, 1e-3};
  th.at_C = 20.0;
  th.gradient_C_per_m = {500.0, -100.0};  // 0.5 and -0.1 C per mm
  EXPECT_NEAR(th.temperature_C({3e-3, 2e-3}), 20.0 + 1.0 - 0.1, 1e-12);
}

// A straight worm along +x, head at +x, moving with centroid x(t).
std::vector<analysis::MidlineFrame> track(double (*x)(double)) {
  std::vector<analysis::MidlineFrame> frames;
  for (int k = 0; k <= 400; ++k) {
    analysis::MidlineFrame f;
    f.time = 0.01 * k;
    for (int i = 0; i < 5; ++i) f.points.emplace_back(x(f.time) + 0.5e-3 - 0.25e-3 * i, 0.0);
    frames.push_back(f);
  }
  return frames;
}

TEST(ReversalLatency, FindsTheTurningPointOfTheTravel) {
  // Forward at 0.1 mm/s until 2.5 s, then backward: the reversal starts 0.5 s
  // after an onset at 2 s.
  const auto frames = track([](double t) { return t < 2.5 ? 1e-4 * t : 2.5e-4 - 1e-4 * (t - 2.5); });
  const auto latency = analysis::reversal_latency(frames, 2.0);
  ASSERT_TRUE(latency.has_value());
  EXPECT_NEAR(*latency, 0.5, 1e-9);
  // Undulation-sized wobble (10 um back and forth) on a forward crawl is no reversal.
  const auto wobble = track([](double t) { return 1e-4 * t + 1e-5 * std::sin(6.0 * t); });
  EXPECT_FALSE(analysis::reversal_latency(wobble, 1.0).has_value());
}

TEST(SceneStimuli, KeysAreCheckedAndResolved) {
  const auto base = nlohmann::json::parse(R"({"driver": {"type": "neural", "ablate": ["AVB"]},
      "stimuli": [{"type": "touch", "time_s": 1.5, "position": 0.2}]})");
  const scene::Scene s = scene::parse_scene(base, "t.json");
  ASSERT_EQ(s.stimuli.size(), 1u);
  const auto* touch = stimuli::find_stimulus<stimuli::TouchStimulus>(s.stimuli);
  ASSERT_NE(touch, nullptr);
  EXPECT_EQ(touch->time, 1.5);
  EXPECT_EQ(touch->force_uN, 1.0);
  EXPECT_EQ(s.resolved["stimuli"][0]["duration_s"], 1.0);
  EXPECT_EQ(s.neural.ablate, std::vector<std::string>{"AVB"});

  const auto error = [&](const char* patch) {
    nlohmann::json doc = base;
    doc.merge_patch(nlohmann::json::parse(patch));
    try {
      scene::parse_scene(doc, "t.json");
    } catch (const scene::SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error(R"({"stimuli": [{"position": 1.5}]})").find("t.json: stimuli[0].position: 1.5 is out of range"),
            std::string::npos);
  EXPECT_NE(error(R"({"stimuli": [{"type": "smell"}]})").find("stimuli[0].type: 'smell' is not allowed"),
            std::string::npos);
  EXPECT_NE(error(R"({"stimuli": [{"when": 1}]})").find("stimuli[0].when: unknown key"), std::string::npos);
  EXPECT_NE(error(R"({"stimuli": {"type": "touch"}})").find("stimuli: must be an array"), std::string::npos);
  EXPECT_NE(error(R"({"driver": {"ablate": "AVB"}})").find("driver.ablate: must be an array of strings"),
            std::string::npos);
  EXPECT_NE(error(R"({"driver": {"type": "sine", "ablate": null}})").find("stimuli: stimuli are sensed by neurons"),
            std::string::npos);
}

std::string component(const std::vector<std::string>& lines, const std::string& name) {
  for (const std::string& l : lines)
    if (l.rfind(name + ": ", 0) == 0) return l.substr(name.size() + 2);
  return "(absent)";
}

// What the nose senses, step by step, against the definitions worked out
// here from the nose's position: ASEL the attractant's rise above a
// first-order lag of it, ASER the fall, ASH the repellent itself, AFD the
// temperature's change signed by the side of the preferred one. The body is
// carried 20 um along x between steps so that every level changes.
TEST(Senses, LevelsFollowTheirDefinitionsAtTheNose) {
  physics::ModelParams params = physics::preset_physiological();
  params.body.rings = 13;
  const physics::Model model = physics::Model::worm(params);
  physics::State state = model.initial_state({});
  physics::Stepper stepper(model);
  const Circuit circuit = neural::motor_circuit();
  auto backend = engine::make_float_backend(circuit.network, params.dt);
  bridge::SensoryParams sp;
  sp.senses.adaptation_tau_s = 0.01;  // ten steps
  bridge::SensoryEncoder encoder(model, circuit, sp);
  stimuli::ChemicalSource food;
  food.at = {3e-3, 0.0};
  stimuli::ChemicalSource copper;
  copper.repellent = true;
  copper.profile = stimuli::ChemicalSource::Profile::diffusion;
  copper.at = {-2e-3, 1e-3};
  stimuli::ThermalGradient heat;
  heat.gradient_C_per_m = {1000.0, 0.0};  // 1 C/mm, warmer ahead
  heat.preferred_C = 15.0;                // the worm is above it
  const stimuli::StimulusList env{std::make_shared<stimuli::ChemicalSource>(food),
                                  std::make_shared<stimuli::ChemicalSource>(copper),
                                  std::make_shared<stimuli::ThermalGradient>(heat)};
  bridge::ClosedLoop loop(model, state, stepper, *backend, encoder, {}, &env);
  const int asel = circuit.network.find("ASEL"), aser = circuit.network.find("ASER");
  double c_lag = 0.0, t_lag = 0.0;
  for (int step = 0; step < 40; ++step) {
    for (Eigen::Index i = 0; i < state.x.size(); i += 3) state.x[i] += 20e-6;
    const physics::Vec3 nose = physics::ring_centres(model, state.x).front();
    const Eigen::Vector2d at(nose.x(), nose.y());
    const double c = food.concentration_mM(at), t = heat.temperature_C(at);
    if (step == 0) c_lag = c, t_lag = t;
    loop.advance();
    using neural::Sense;
    EXPECT_NEAR(bridge::level(loop.senses(), Sense::attractant_rise), c - c_lag, 1e-12) << step;
    EXPECT_NEAR(bridge::level(loop.senses(), Sense::attractant_fall), c_lag - c, 1e-12) << step;
    EXPECT_NEAR(bridge::level(loop.senses(), Sense::repellent), copper.concentration_mM(at), 1e-12) << step;
    EXPECT_NEAR(bridge::level(loop.senses(), Sense::warmth), t - t_lag, 1e-9) << step;
    // The encoder's drive is the gain times the level (nothing else reaches them).
    EXPECT_NEAR(loop.drive()[static_cast<std::size_t>(asel)], sp.senses.attractant_mV_per_mM * (c - c_lag), 1e-9);
    EXPECT_NEAR(loop.drive()[static_cast<std::size_t>(aser)], sp.senses.attractant_mV_per_mM * (c_lag - c), 1e-9);
    c_lag += 0.1 * (c - c_lag);
    t_lag += 0.1 * (t - t_lag);
  }
  EXPECT_GT(bridge::level(loop.senses(), neural::Sense::attractant_rise), 0.0) << "moving towards the food";
  EXPECT_GT(bridge::level(loop.senses(), neural::Sense::warmth), 0.0) << "warming above the preferred temperature";
}

// The error a scene text gets from parsing it and building its circuit
// must contain `fragment`.
void expect_scene_error(const char* text, const std::string& fragment) {
  std::string what = "no error";
  try {
    scene::scene_circuit(scene::parse_scene(nlohmann::json::parse(text), "t.json"));
  } catch (const scene::SceneError& e) {
    what = e.what();
  }
  EXPECT_NE(what.find(fragment), std::string::npos) << what;
}

// Taps every `period_s` for 0.2 s: the level at each onset against the
// closed form of the habituation: recovery towards 1 with tau, a decrement
// h as each tap ends, recovery again until the next onset,
// and the ordering Rankin et al. 1990 found: shorter intervals habituate
// further.
std::vector<double> tap_onset_levels(double period_s, int taps, double force_uN) {
  physics::ModelParams params = physics::preset_physiological();
  params.body.rings = 13;
  const physics::Model model = physics::Model::worm(params);
  const Circuit circuit = neural::motor_circuit();
  bridge::SensoryEncoder encoder(model, circuit, {});
  const double dt = 1e-3;
  const auto period = static_cast<int>(std::lround(period_s / dt));
  std::vector<double> onsets;
  for (int k = 0; k < taps * period; ++k) {
    stimuli::Exposure e;
    if (k % period < 200) e.gentle_anterior_uN = force_uN;
    const bridge::SenseLevels l = encoder.sense(e, dt);
    if (k % period == 0) onsets.push_back(bridge::level(l, neural::Sense::gentle_touch_anterior));
    if (k % period == 199) {  // a touch is felt at one level throughout (recovering by < 0.4 %)
      EXPECT_NEAR(bridge::level(l, neural::Sense::gentle_touch_anterior), onsets.back(), 4e-3 * force_uN);
      EXPECT_EQ(bridge::level(l, neural::Sense::gentle_touch_posterior), 0.0);
    }
  }
  return onsets;
}

TEST(Senses, RepeatedTapsHabituateAndRecoverWithTheirTimeConstant) {
  const neural::SenseGains g;
  for (const double period : {2.0, 10.0}) {
    const std::vector<double> levels = tap_onset_levels(period, 6, 2.0);
    double r = 1.0;
    for (std::size_t n = 0; n < levels.size(); ++n) {
      EXPECT_NEAR(levels[n], 2.0 * r, 1e-5) << "tap " << n << " every " << period << " s";
      const auto recovered = [&](double from, double s) { return 1.0 - (1.0 - from) * std::exp(-s / g.touch_recovery_tau_s); };
      r = recovered((1.0 - g.touch_habituation) * recovered(r, 0.2), period - 0.2);
    }
  }
  EXPECT_LT(tap_onset_levels(2.0, 6, 2.0).back(), tap_onset_levels(10.0, 6, 2.0).back());
}

TEST(Scene, ChemicalAndTemperatureStimuliParse) {
  const scene::Scene s = scene::parse_scene(nlohmann::json::parse(R"({
      "driver": {"type": "neural", "senses": {"attractant_mV_per_mM": 50}},
      "stimuli": [{"type": "chemical", "at_mm": [2, -1], "sigma_mm": 0.5},
                  {"type": "chemical", "kind": "repellent", "profile": "diffusion", "radius_mm": 0.1},
                  {"type": "temperature", "gradient_C_per_mm": [0, 0.5], "preferred_C": 25},
                  {"type": "harsh_touch", "time_s": 1, "position": 0.8},
                  {"type": "tap", "time_s": 2}]})"),
                                              "t.json");
  ASSERT_EQ(s.stimuli.size(), 5u);
  const auto& source0 = dynamic_cast<const stimuli::ChemicalSource&>(*s.stimuli[0]);
  const auto& source1 = dynamic_cast<const stimuli::ChemicalSource&>(*s.stimuli[1]);
  EXPECT_EQ(source0.at, Eigen::Vector2d(2e-3, -1e-3));
  EXPECT_DOUBLE_EQ(source0.sigma_m, 0.5e-3);
  EXPECT_TRUE(source1.repellent);
  EXPECT_EQ(source1.profile, stimuli::ChemicalSource::Profile::diffusion);
  const auto* thermal = stimuli::find_stimulus<stimuli::ThermalGradient>(s.stimuli);
  ASSERT_NE(thermal, nullptr);
  EXPECT_DOUBLE_EQ(thermal->gradient_C_per_m.y(), 500.0);
  EXPECT_EQ(s.neural.senses.attractant_mV_per_mM, 50.0);
  const auto& touch0 = dynamic_cast<const stimuli::TouchStimulus&>(*s.stimuli[3]);
  const auto& touch1 = dynamic_cast<const stimuli::TouchStimulus&>(*s.stimuli[4]);
  EXPECT_EQ(touch0.kind, stimuli::TouchStimulus::Kind::harsh);
  EXPECT_EQ(touch0.force_uN, 100.0) << "harsh touch defaults to a wire pick's force";
  EXPECT_EQ(touch1.kind, stimuli::TouchStimulus::Kind::tap);
  EXPECT_EQ(s.resolved["stimuli"][4]["duration_s"], 0.2);
  EXPECT_FALSE(s.resolved["stimuli"][4].contains("position")) << "a tap has no position";

  expect_scene_error(R"({"driver": {"type": "neural"}, "stimuli": [{"type": "chemical", "kind": "food"}]})", "t.json: stimuli[0].kind: 'food' is not allowed; allowed: attractant, repellent");
  expect_scene_error(R"({"driver": {"type": "neural"}, "stimuli": [{"type": "temperature"}, {"type": "temperature"}]})", "stimuli[1].type: a scene has at most one temperature field");
  expect_scene_error(R"({"driver": {"type": "neural"}, "stimuli": [{"type": "chemical", "at_mm": [1]}]})", "stimuli[0].at_mm: must be an array of two numbers");
  expect_scene_error(R"({"driver": {"type": "neural"}, "stimuli": [{"type": "tap", "position": 0.5}]})", "stimuli[0].position: unknown key");
  expect_scene_error(R"({"driver": {"type": "neural", "senses": {"smell": 1}}})", "driver.senses.smell: unknown key");
  expect_scene_error(R"({"stimuli": [{"type": "chemical"}]})", "stimuli are sensed by neurons");
}

TEST(Scene, NeuronOverridesApplyByClassThenName) {
  const scene::Scene s = scene::parse_scene(nlohmann::json::parse(R"({
      "driver": {"type": "neural"},
      "neurons": {"overrides": {"DB": {"model": "graded", "rest_mV": -40},
                                "DB_u3": {"rest_mV": -50},
                                "AVB": {"leak_nS": 0.5, "capacitance_pF": 4}}}})"),
                                              "t.json");
  const Circuit c = scene::scene_circuit(s);
  const auto& neurons = c.network.neurons;
  const auto get = [&](const char* name) { return neurons[static_cast<std::size_t>(c.network.find(name))]; };
  EXPECT_EQ(get("DB_u1").model, neural::NeuronModel::graded);
  EXPECT_EQ(get("DB_u1").rest_mV, -40.0);
  EXPECT_EQ(get("DB_u3").model, neural::NeuronModel::graded);
  EXPECT_EQ(get("DB_u3").rest_mV, -50.0) << "the name, sorted after its class, wins";
  EXPECT_EQ(get("VB_u1").model, neural::NeuronModel::bistable) << "other classes keep theirs";
  EXPECT_EQ(get("AVB").leak_nS, 0.5);
  EXPECT_EQ(get("AVB").capacitance_pF, 4.0);
  EXPECT_EQ(get("AVA").leak_nS, 5.0) << "AVA keeps its own (50 pF x 0.1 nS/pF)";

  expect_scene_error(R"({"driver": {"type": "neural"}, "neurons": {"overrides": {"XYZ": {"rest_mV": 0}}}})", "t.json: neurons.overrides: 'XYZ' names no neuron");
  expect_scene_error(R"({"driver": {"type": "neural"}, "neurons": {"overrides": {"AVB": {}}}})", "neurons.overrides.AVB: sets nothing");
  expect_scene_error(R"({"driver": {"type": "neural"}, "neurons": {"overrides": {"AVB": {"model": "spiking"}}}})", "neurons.overrides.AVB.model: 'spiking' is not allowed; allowed: graded, bistable");
  expect_scene_error(R"({"driver": {"type": "neural"}, "neurons": {"overrides": {"AVB": {"rest_mV": 300}}}})", "neurons.overrides.AVB.rest_mV: 300 is out of range");
  expect_scene_error(R"({"neurons": {"noise_mV": 1}})", "t.json: neurons: needs driver.type \"neural\"");
}

// A neural scene's muscles get the damping the proprioceptive circuit needs
// (scene.hpp, kNeuralMuscleDamping) unless the scene sets its own; a sine
// scene keeps the preset's.
TEST(Scene, NeuralScenesDefaultToTheCircuitsMuscleDamping) {
  const auto parse = [](const char* text) { return scene::parse_scene(nlohmann::json::parse(text), "t.json"); };
  const scene::Scene neural = parse(R"({"driver": {"type": "neural"}})");
  EXPECT_EQ(neural.physics.muscle.damping, scene::kNeuralMuscleDamping);
  EXPECT_EQ(neural.resolved["worm"]["muscle_spring"]["damping"], scene::kNeuralMuscleDamping) << "recorded";
  EXPECT_EQ(neural.physics.ring.damping, physics::preset_seed2014().ring.damping) << "the rings keep theirs";
  EXPECT_EQ(parse(R"({"worm": {"muscle_spring": {"damping": 0.002}}, "driver": {"type": "neural"}})")
                .physics.muscle.damping, 0.002);
  EXPECT_EQ(parse(R"({})").physics.muscle.damping, physics::preset_seed2014().muscle.damping);
  EXPECT_EQ(parse(R"({"worm": {"preset": "physiological"}, "driver": {"type": "sine"}})").physics.muscle.damping,
            physics::preset_physiological().muscle.damping);
}

// The noise is a pure function of (seed, step, neuron): standard normal,
// reproducible, and different for another seed, step or neuron.
TEST(Noise, SamplesAreStandardNormalAndReproducible) {
  double sum = 0, sum2 = 0, beyond2 = 0;
  constexpr int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = bridge::noise_sample(3, static_cast<std::uint64_t>(i / 100), static_cast<std::uint64_t>(i % 100));
    sum += x;
    sum2 += x * x;
    beyond2 += std::abs(x) > 2.0;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.015);
  EXPECT_NEAR(beyond2 / n, 0.0455, 0.003);  // P(|x| > 2) of a standard normal
  EXPECT_EQ(bridge::noise_sample(3, 10, 4), bridge::noise_sample(3, 10, 4));
  EXPECT_NE(bridge::noise_sample(3, 10, 4), bridge::noise_sample(4, 10, 4));
  EXPECT_NE(bridge::noise_sample(3, 10, 4), bridge::noise_sample(3, 11, 4));
  EXPECT_NE(bridge::noise_sample(3, 10, 4), bridge::noise_sample(3, 10, 5));
}

// Only the senses a stimulus drives get a channel.
TEST(ExplainScene, ListsTheSensesTheStimuliDrive) {
  const auto lines = scene::explain_scene(scene::parse_scene(nlohmann::json::parse(R"({
      "driver": {"type": "neural"},
      "stimuli": [{"type": "chemical"}, {"type": "harsh_touch", "position": 0.9}]})"),
                                                               "t.json"));
  EXPECT_EQ(component(lines, "sense: attractant rising"), "1 neuron (ASEL)");
  EXPECT_EQ(component(lines, "sense: attractant falling"), "1 neuron (ASER)");
  EXPECT_EQ(component(lines, "sense: harsh touch, posterior"), "1 neuron (PVD)");
  EXPECT_EQ(component(lines, "sense: harsh touch, anterior"), "(absent)");
  EXPECT_EQ(component(lines, "sense: gentle touch, anterior"), "(absent)");
  EXPECT_EQ(component(lines, "sense: warmth"), "(absent)");
}

// `lockworm check --explain`: the scene's model lists only what it names,
// and the engine's cycle count falls with the circuit.
TEST(ExplainScene, ListsOnlyWhatTheSceneNames) {
  const auto neural = nlohmann::json::parse(R"({"worm": {"preset": "physiological"}, "driver": {"type": "neural"}})");
  const auto intact = scene::explain_scene(scene::parse_scene(neural, "n.json"));
  EXPECT_NE(component(intact, "floor contact").find("Signorini/Coulomb"), std::string::npos);
  EXPECT_EQ(component(intact, "drag"), "none");
  EXPECT_NE(component(intact, "stimuli").find("no sensory channel"), std::string::npos);

  auto water = neural;
  water["medium"] = {{"type", "liquid"}};
  const auto swim = scene::explain_scene(scene::parse_scene(water, "w.json"));
  EXPECT_EQ(component(swim, "floor contact"), "none (no floor)");
  EXPECT_EQ(component(swim, "gravity"), "none");
  EXPECT_NE(component(swim, "drag").find("resistive force"), std::string::npos);

  const auto cycles = [](const std::string& engine) {
    const auto at = engine.find(" engine cycles");
    return std::stoi(engine.substr(engine.rfind(' ', at - 1) + 1));
  };
  auto ablated = neural;
  ablated["driver"]["ablate"] = {"DB", "VB"};
  const auto fewer = scene::explain_scene(scene::parse_scene(ablated, "a.json"));
  EXPECT_LT(cycles(component(fewer, "neural engine")), cycles(component(intact, "neural engine")));

  const auto sine = scene::explain_scene(scene::parse_scene(nlohmann::json::object(), "s.json"));
  EXPECT_EQ(component(sine, "neural engine"), "none");
}

}  // namespace
}  // namespace lockworm
