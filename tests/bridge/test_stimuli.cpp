// Experiments' building blocks against hand-worked cases: ablation (names,
// classes, renumbering, errors), the touch schedule, the reversal latency on
// synthetic tracks, and the scene keys that carry them.
#include <gtest/gtest.h>

#include <cmath>

#include "bridge/circuits.hpp"
#include "bridge/scene.hpp"
#include "bridge/scene_model.hpp"
#include "bridge/stimuli.hpp"

namespace lockworm {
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
  for (const auto& t : c.touch) EXPECT_NE(c.network.neurons[static_cast<std::size_t>(t.neuron)].name, "ALM");
}

TEST(Ablate, AnUnknownNameIsAnError) {
  Circuit c = neural::motor_circuit();
  try {
    neural::ablate(c, {"AVB", "XYZ"});
    FAIL() << "no error";
  } catch (const neural::NetworkError& e) {
    EXPECT_NE(std::string(e.what()).find("'XYZ'"), std::string::npos) << e.what();
  }
  // "AV" is no class: AVA/AVB continue with letters that are not sides.
  EXPECT_THROW(neural::ablate(c, {"AV"}), neural::NetworkError);
}

TEST(Touch, ForcesAddUpByHalfWhileActive) {
  const std::vector<bridge::TouchStimulus> t{{1.0, 0.5, 0.1, 2.0}, {1.2, 1.0, 0.3, 1.0}, {1.0, 2.0, 0.9, 4.0}};
  EXPECT_EQ(bridge::touch_at(t, 0.99).anterior_uN, 0.0);
  EXPECT_EQ(bridge::touch_at(t, 1.0).anterior_uN, 2.0);
  EXPECT_EQ(bridge::touch_at(t, 1.3).anterior_uN, 3.0);
  EXPECT_EQ(bridge::touch_at(t, 1.5).anterior_uN, 1.0) << "the first touch ends at 1.5 (half-open)";
  EXPECT_EQ(bridge::touch_at(t, 1.5).posterior_uN, 4.0);
  EXPECT_EQ(bridge::touch_at(t, 3.0).posterior_uN, 0.0);
}

// A straight worm along +x, head at +x, moving with centroid x(t).
std::vector<physics::MidlineFrame> track(double (*x)(double)) {
  std::vector<physics::MidlineFrame> frames;
  for (int k = 0; k <= 400; ++k) {
    physics::MidlineFrame f;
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
  const auto latency = bridge::reversal_latency(frames, 2.0);
  ASSERT_TRUE(latency.has_value());
  EXPECT_NEAR(*latency, 0.5, 1e-9);
  // Undulation-sized wobble (10 um back and forth) on a forward crawl is no reversal.
  const auto wobble = track([](double t) { return 1e-4 * t + 1e-5 * std::sin(6.0 * t); });
  EXPECT_FALSE(bridge::reversal_latency(wobble, 1.0).has_value());
}

TEST(SceneStimuli, KeysAreCheckedAndResolved) {
  const auto base = nlohmann::json::parse(R"({"driver": {"type": "neural", "ablate": ["AVB"]},
      "stimuli": [{"type": "touch", "time_s": 1.5, "position": 0.2}]})");
  const bridge::Scene s = bridge::parse_scene(base, "t.json");
  ASSERT_EQ(s.touches.size(), 1u);
  EXPECT_EQ(s.touches[0].time, 1.5);
  EXPECT_EQ(s.touches[0].force_uN, 1.0);
  EXPECT_EQ(s.resolved["stimuli"][0]["duration_s"], 1.0);
  EXPECT_EQ(s.neural.ablate, std::vector<std::string>{"AVB"});

  const auto error = [&](const char* patch) {
    nlohmann::json doc = base;
    doc.merge_patch(nlohmann::json::parse(patch));
    try {
      bridge::parse_scene(doc, "t.json");
    } catch (const bridge::SceneError& e) {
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
  EXPECT_NE(error(R"({"driver": {"type": "sine", "ablate": null}})").find("stimuli: touch is sensed by neurons"),
            std::string::npos);
}

std::string component(const std::vector<std::string>& lines, const std::string& name) {
  for (const std::string& l : lines)
    if (l.rfind(name + ": ", 0) == 0) return l.substr(name.size() + 2);
  return "(absent)";
}

// `lockworm check --explain`: the scene's model lists only what it names,
// and the engine's cycle count falls with the circuit.
TEST(ExplainScene, ListsOnlyWhatTheSceneNames) {
  const auto neural = nlohmann::json::parse(R"({"worm": {"preset": "physiological"}, "driver": {"type": "neural"}})");
  const auto intact = bridge::explain_scene(bridge::parse_scene(neural, "n.json"));
  EXPECT_NE(component(intact, "floor contact").find("Signorini/Coulomb"), std::string::npos);
  EXPECT_EQ(component(intact, "drag"), "none");
  EXPECT_EQ(component(intact, "touch"), "none (no touch stimulus)");

  auto water = neural;
  water["medium"] = {{"type", "liquid"}};
  const auto swim = bridge::explain_scene(bridge::parse_scene(water, "w.json"));
  EXPECT_EQ(component(swim, "floor contact"), "none (no floor)");
  EXPECT_EQ(component(swim, "gravity"), "none");
  EXPECT_NE(component(swim, "drag").find("resistive force"), std::string::npos);

  const auto cycles = [](const std::string& engine) {
    const auto at = engine.find(" engine cycles");
    return std::stoi(engine.substr(engine.rfind(' ', at - 1) + 1));
  };
  auto ablated = neural;
  ablated["driver"]["ablate"] = {"DB", "VB"};
  const auto fewer = bridge::explain_scene(bridge::parse_scene(ablated, "a.json"));
  EXPECT_LT(cycles(component(fewer, "neural engine")), cycles(component(intact, "neural engine")));

  const auto sine = bridge::explain_scene(bridge::parse_scene(nlohmann::json::object(), "s.json"));
  EXPECT_EQ(component(sine, "neural engine"), "none");
}

}  // namespace
}  // namespace lockworm
