// The plate vibration, the stimulus kind added to prove that a kind lives in
// its own file: its force against a numerical quadrature of the raised
// cosine, its scene keys and errors, and the touch neurons feeling it in
// closed loop.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "bridge/closed_loop.hpp"
#include "engine/backend.hpp"
#include "neural/circuits.hpp"
#include "physics/params.hpp"
#include "scene/scene.hpp"
#include "scene/scene_model.hpp"
#include "stimuli/vibration.hpp"

namespace lockworm {
namespace {

stimuli::PlateVibration vibration(double time, double duration, double f, double amplitude) {
  stimuli::PlateVibration v;
  v.time = time, v.duration = duration, v.frequency_hz = f, v.amplitude_uN = amplitude;
  return v;
}

// The mean of F(t) = A (1 - cos 2 pi f (t - t0)) / 2 over [a, b), by the
// midpoint rule with many points: an independent check of the closed form.
double quadrature(const stimuli::PlateVibration& v, double a, double b) {
  const int n = 200000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = a + (b - a) * (i + 0.5) / n;
    if (t >= v.time && t < v.time + v.duration)
      sum += v.amplitude_uN * 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * v.frequency_hz * (t - v.time)));
  }
  return sum / n;
}

TEST(PlateVibration, MeanForceMatchesQuadrature) {
  const auto v = vibration(1.0, 0.5, 37.0, 4.0);
  for (const auto& [a, b] : {std::pair{1.0, 1.001}, {1.0123, 1.0133}, {0.9995, 1.0005}, {1.4995, 1.5005},
                             {1.2, 1.3}, {0.0, 3.0}})
    EXPECT_NEAR(v.mean_force_uN(a, b), quadrature(v, a, b), 1e-6) << a << ".." << b;
  EXPECT_EQ(v.mean_force_uN(0.0, 0.999), 0.0) << "before the window";
  EXPECT_EQ(v.mean_force_uN(1.5, 2.0), 0.0) << "after it (half-open)";
}

// Faster than the neural step, the vibration is felt as its mean, A / 2.
TEST(PlateVibration, AVibrationFasterThanTheStepIsNotAliased) {
  const auto v = vibration(0.0, 10.0, 1000.0, 2.0);  // exactly one period per 1 ms step
  stimuli::Exposure e;
  v.expose({0.005, 1e-3, {}}, e);
  EXPECT_NEAR(e.gentle_anterior_uN, 1.0, 1e-12);
  EXPECT_NEAR(e.gentle_posterior_uN, 1.0, 1e-12);
  EXPECT_EQ(e.harsh_anterior_uN, 0.0) << "a vibration is gentle touch";
}

scene::Scene parse(const char* text) { return scene::parse_scene(nlohmann::json::parse(text), "v.json"); }

std::string error_of(const char* text) {
  try {
    parse(text);
  } catch (const scene::SceneError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PlateVibration, SceneKeysAreReadResolvedAndChecked) {
  const scene::Scene s = parse(R"({"driver": {"type": "neural"},
      "stimuli": [{"type": "vibration", "time_s": 1, "frequency_hz": 40, "amplitude_uN": 3}]})");
  const auto* v = stimuli::find_stimulus<stimuli::PlateVibration>(s.stimuli);
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->time, 1.0);
  EXPECT_EQ(v->frequency_hz, 40.0);
  EXPECT_EQ(v->amplitude_uN, 3.0);
  EXPECT_EQ(s.resolved["stimuli"][0]["duration_s"], 1.0);
  const auto driven = scene::driven_senses(s);
  EXPECT_TRUE(driven[static_cast<std::size_t>(neural::Sense::gentle_touch_anterior)]);
  EXPECT_TRUE(driven[static_cast<std::size_t>(neural::Sense::gentle_touch_posterior)]);
  EXPECT_FALSE(driven[static_cast<std::size_t>(neural::Sense::harsh_touch_anterior)]);

  EXPECT_NE(error_of(R"({"driver": {"type": "neural"}, "stimuli": [{"type": "vibration", "frequency_hz": 0}]})")
                .find("v.json: stimuli[0].frequency_hz: 0 is out of range; allowed: 0.1..10000 Hz"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"driver": {"type": "neural"}, "stimuli": [{"type": "vibration", "position": 0.1}]})")
                .find("stimuli[0].position: unknown key"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"stimuli": [{"type": "vibration"}]})").find("stimuli are sensed by neurons"),
            std::string::npos);
}

// In closed loop the touch neurons' sense level at each step is the mean
// force over that step, and their drive the touch gain times it.
TEST(PlateVibration, TouchNeuronsFeelItInClosedLoop) {
  physics::ModelParams params = physics::preset_physiological();
  params.body.rings = 13;
  const physics::Model model = physics::Model::worm(params);
  physics::State state = model.initial_state({});
  physics::Stepper stepper(model);
  const neural::Circuit circuit = neural::motor_circuit();
  auto backend = engine::make_float_backend(circuit.network, params.dt);
  bridge::SensoryEncoder encoder(model, circuit, {});
  const auto v = std::make_shared<stimuli::PlateVibration>(vibration(0.002, 0.01, 150.0, 2.0));
  const stimuli::StimulusList list{v};
  bridge::ClosedLoop loop(model, state, stepper, *backend, encoder, {}, &list);
  const int alm = circuit.network.find("ALM");
  ASSERT_GE(alm, 0);
  double felt = 0.0;
  for (int step = 0; step < 20; ++step) {
    const double t = state.time;
    loop.advance();
    const double expected = v->mean_force_uN(t, t + params.dt);
    EXPECT_NEAR(bridge::level(loop.senses(), neural::Sense::gentle_touch_anterior), expected, 1e-12) << step;
    EXPECT_NEAR(loop.drive()[static_cast<std::size_t>(alm)], encoder.gain(neural::Sense::gentle_touch_anterior) * expected,
                1e-9);
    felt += expected;
  }
  EXPECT_GT(felt, 0.0);
}

}  // namespace
}  // namespace lockworm
