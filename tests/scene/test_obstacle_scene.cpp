// The scene's `obstacles` key: values in SI, defaults resolved, every error
// naming the file and the key path with what is allowed, a worm starting
// inside an obstacle rejected by name, and the --explain lines.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "scene/obstacles.hpp"
#include "scene/scene.hpp"
#include "scene/scene_model.hpp"
#include "physics/integrator.hpp"

namespace lockworm::scene {

using namespace lockworm::stimuli;

namespace {

using nlohmann::json;

const json kScene = json::parse(R"({"worm": {"preset": "physiological"},
    "obstacles": [{"type": "pillar", "x_mm": 0.2, "y_mm": 0.25, "radius_mm": 0.1, "mu": 0.2},
                  {"type": "wall", "x_mm": 0, "y_mm": -0.3, "normal": [0, 2]}]})");

std::string error_of(const json& patch) {
  json doc = kScene;
  doc.merge_patch(patch);
  try {
    parse_scene(doc, "p.json");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "no error";
}

std::string error_of_obstacle(std::size_t index, const json& replacement) {
  json doc = kScene;
  doc["obstacles"][index] = replacement;
  try {
    parse_scene(doc, "p.json");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ObstacleScene, KeysAreReadInSiAndResolved) {
  const Scene s = parse_scene(kScene, "p.json");
  ASSERT_EQ(s.physics.obstacles.size(), 2u);
  const physics::Obstacle& pillar = s.physics.obstacles[0];
  EXPECT_EQ(pillar.kind, physics::ObstacleKind::pillar);
  EXPECT_DOUBLE_EQ(pillar.x, 0.2e-3);
  EXPECT_DOUBLE_EQ(pillar.y, 0.25e-3);
  EXPECT_DOUBLE_EQ(pillar.radius, 0.1e-3);
  EXPECT_DOUBLE_EQ(pillar.mu, 0.2);
  const physics::Obstacle& wall = s.physics.obstacles[1];
  EXPECT_EQ(wall.kind, physics::ObstacleKind::wall);
  EXPECT_DOUBLE_EQ(wall.y, -0.3e-3);
  EXPECT_DOUBLE_EQ(wall.normal_x, 0.0);
  EXPECT_DOUBLE_EQ(wall.normal_y, 1.0);  // normalised
  EXPECT_EQ(wall.mu, 0.0);               // the default: frictionless
  EXPECT_EQ(s.resolved["obstacles"][1]["mu"], 0.0);
  EXPECT_EQ(s.resolved["obstacles"][1]["normal"], json::array({0.0, 2.0}));
  EXPECT_EQ(s.resolved["obstacles"][0]["radius_mm"], 0.1);
  // The resolved scene reads back to the same obstacles.
  const Scene again = parse_scene(s.resolved, "resolved.json");
  ASSERT_EQ(again.physics.obstacles.size(), 2u);
  EXPECT_EQ(again.physics.obstacles[1].normal_y, wall.normal_y);
  EXPECT_EQ(again.physics.obstacles[0].radius, pillar.radius);
  // No key, no obstacles; the resolved scene says so.
  const Scene none = parse_scene(json::object(), "n.json");
  EXPECT_TRUE(none.physics.obstacles.empty());
  EXPECT_EQ(none.resolved["obstacles"], json::array());
}

TEST(ObstacleScene, ErrorsNameTheFileAndTheKeyPath) {
  const auto has = [](const std::string& message, const std::string& part) {
    return message.find(part) != std::string::npos;
  };
  std::string e = error_of_obstacle(0, {{"type", "pillar"}, {"x_mm", 1}, {"y_mm", 1}, {"radius_mm", 0}});
  EXPECT_TRUE(has(e, "p.json: obstacles[0].radius_mm: 0 is out of range; allowed: 0.001..100 mm")) << e;
  e = error_of_obstacle(1, {{"type", "pillar"}, {"x_mm", 1}, {"y_mm", 1}});
  EXPECT_TRUE(has(e, "p.json: obstacles[1].radius_mm: missing; required for a pillar")) << e;
  e = error_of_obstacle(1, {{"type", "post"}, {"x_mm", 1}});
  EXPECT_TRUE(has(e, "obstacles[1].type: 'post' is not allowed; allowed: pillar, wall")) << e;
  e = error_of_obstacle(1, {{"x_mm", 1}});
  EXPECT_TRUE(has(e, "obstacles[1].type: missing")) << e;
  e = error_of_obstacle(1, {{"type", "wall"}, {"x_mm", 1}, {"y_mm", 1}, {"normal", {0, 0}}});
  EXPECT_TRUE(has(e, "obstacles[1].normal: [0, 0] is not allowed; allowed: [nx, ny]")) << e;
  e = error_of_obstacle(1, {{"type", "wall"}, {"x_mm", 1}, {"y_mm", 1}, {"normal", 1}});
  EXPECT_TRUE(has(e, "obstacles[1].normal: must be an array of two numbers")) << e;
  e = error_of_obstacle(0, {{"type", "pillar"}, {"x_mm", "1"}, {"y_mm", 1}, {"radius_mm", 0.1}});
  EXPECT_TRUE(has(e, "obstacles[0].x_mm: must be a number; allowed: -1000..1000 mm")) << e;
  e = error_of_obstacle(0, {{"type", "pillar"}, {"x_mm", 1}, {"y_mm", 1}, {"radius_mm", 0.1}, {"mu", -1}});
  EXPECT_TRUE(has(e, "obstacles[0].mu: -1 is out of range; allowed: 0..10")) << e;
  e = error_of_obstacle(0, {{"type", "pillar"}, {"x_mm", 1}, {"y_mm", 1}, {"radius_mm", 0.1}, {"height_mm", 1}});
  EXPECT_TRUE(has(e, "obstacles[0].height_mm: unknown key; allowed here: type, x_mm, y_mm, radius_mm, mu")) << e;
  e = error_of_obstacle(0, json::array({1, 2}));
  EXPECT_TRUE(has(e, "p.json: obstacles[0]: must be a JSON object")) << e;
  e = error_of({{"obstacles", {{"type", "pillar"}}}});
  EXPECT_TRUE(has(e, "p.json: obstacles: must be an array of objects")) << e;
}

// The default pose puts the 1 mm worm on x in [-0.5, 0.5] mm at y = 0.
TEST(ObstacleScene, AWormStartingInsideAnObstacleIsASceneError) {
  std::string e = error_of_obstacle(1, {{"type", "pillar"}, {"x_mm", 0.3}, {"y_mm", 0.05}, {"radius_mm", 0.1}});
  EXPECT_NE(e.find("p.json: obstacles[1]: the worm starts inside this pillar"), std::string::npos) << e;
  e = error_of_obstacle(1, {{"type", "wall"}, {"x_mm", 0.4}, {"y_mm", 0}, {"normal", {-1, 0}}});
  EXPECT_NE(e.find("p.json: obstacles[1]: the worm starts inside this wall"), std::string::npos) << e;
  // Moving the worm clear of it is enough.
  json moved = kScene;
  moved["obstacles"][1] = {{"type", "wall"}, {"x_mm", 0.4}, {"y_mm", 0}, {"normal", {-1, 0}}};
  moved["worm"]["position_mm"] = {-0.2, 0.0};
  EXPECT_NO_THROW(parse_scene(moved, "p.json"));
}

std::string component(const std::vector<std::string>& lines, const std::string& name) {
  for (const std::string& l : lines)
    if (l.rfind(name + ": ", 0) == 0) return l.substr(name.size() + 2);
  return "(absent)";
}

TEST(ObstacleScene, ExplainListsEachObstacleKind) {
  const auto lines = explain_scene(parse_scene(kScene, "p.json"));
  EXPECT_EQ(component(lines, "pillars"),
            "1 vertical cylinders, radius 0.1 mm, Signorini/Coulomb complementarity in the floor's solver, mu 0.2");
  EXPECT_EQ(component(lines, "walls"),
            "1 vertical half-spaces, Signorini/Coulomb complementarity in the floor's solver, mu 0");
  const auto plain = explain_scene(parse_scene(json::object(), "n.json"));
  EXPECT_EQ(component(plain, "pillars"), "none");
  EXPECT_EQ(component(plain, "walls"), "none");
  // In liquid there is no floor, and the pillars are still solid.
  json liquid = kScene;
  liquid["medium"] = {{"type", "liquid"}};
  const Scene water = parse_scene(liquid, "w.json");
  EXPECT_FALSE(water.physics.floor);
  const auto wet = explain_scene(water);
  EXPECT_EQ(component(wet, "floor contact"), "none (no floor)");
  EXPECT_NE(component(wet, "pillars").find("1 vertical cylinders"), std::string::npos);
}

// A liquid scene with a pillar: no floor, so the contact stage runs for the
// pillar alone, and a worm pushed against it stays outside it.
TEST(ObstacleScene, LiquidSceneSolvesPillarContactsWithoutAFloor) {
  json doc = json::parse(R"({"worm": {"preset": "physiological", "rings": 13, "lying_on": "left"},
      "medium": {"type": "liquid"},
      "obstacles": [{"type": "pillar", "x_mm": 0.0, "y_mm": 0.1405, "radius_mm": 0.1}]})");
  Scene s = parse_scene(doc, "w.json");
  // Pushed towards the pillar (+y) by a uniform field in place of the
  // (absent) gravity; the drag lets it drift at about 2 cm/s.
  s.physics.gravity = physics::Vec3(0.0, 10.0, 0.0);
  // Solved to the default contact tolerance, and to a tight one: how far a
  // node may end inside the pillar shrinks with it (3.7 nm at the default
  // 1e-3 here, 1e-4 of the body's radius).
  for (const auto& [tolerance, depth] : {std::pair{1e-3, 1e-8}, std::pair{1e-9, 1e-9}}) {
    SCOPED_TRACE("contact_tolerance " + std::to_string(tolerance));
    s.physics.contact_tolerance = tolerance;
    const physics::Model m = physics::Model::worm(s.physics);
    physics::Stepper stepper(m);
    physics::State state = m.initial_state(s.pose);
    const physics::Obstacle& pillar = s.physics.obstacles[0];
    int contacts = 0;
    double deepest = 0.0;
    for (int k = 0; k < 50; ++k) {
      stepper.step(state);
      for (int surface : state.contact_surfaces) {
        EXPECT_EQ(surface, 0) << "only the pillar can be touched";
        ++contacts;
      }
      for (int i = 0; i < m.node_count(); ++i)
        deepest = std::min(deepest, physics::surface_distance(pillar, physics::node(state.x, i)).gap);
    }
    EXPECT_GT(contacts, 0);
    EXPECT_GT(deepest, -depth);
  }
}

}  // namespace
}  // namespace lockworm::scene
