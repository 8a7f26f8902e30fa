// The example experiments of scenes/, run end to end through run_scene on
// the hls backend (bit-identical to rtl, tests/bridge/test_closed_loop.cpp),
// each checked for the effect it exists to show.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "run/run.hpp"
#include "scene/scene.hpp"

namespace lockworm::run {

using namespace lockworm::scene;
using namespace lockworm::stimuli;
using namespace lockworm::analysis;

namespace {

namespace fs = std::filesystem;

nlohmann::json run(const std::string& scene_name) {
  const Scene scene = load_scene(fs::path(LOCKWORM_SCENES_DIR) / scene_name);
  const fs::path out = fs::path(::testing::TempDir()) / ("lockworm-" + scene_name);
  RunOptions options;
  options.backend = "hls";
  run_scene(scene, out, options);
  nlohmann::json summary = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  std::printf("%s: %.3f mm, %.3f Hz, wavelength %.2f\n", scene_name.c_str(), summary["distance_mm"].get<double>(),
              summary["frequency_hz"].get<double>(), summary["wavelength_body_lengths"].get<double>());
  fs::remove_all(out);
  return summary;
}

TEST(Experiments, AnteriorTouchReversesAForwardCrawl) {
  const nlohmann::json s = run("touch-anterior.json");
  const auto& response = s["stimuli"]["responses"][0];
  ASSERT_FALSE(response["reversal_latency_s"].is_null()) << "no reversal after the touch";
  const double latency = response["reversal_latency_s"].get<double>();
  std::printf("reversal latency %.3f s\n", latency);
  EXPECT_LT(latency, 1.0);
}

// Weakened, not lost: without AVB's gap load the head unit's B-type neurons
// still latch on the oscillator's drive alone, and the wave runs slower
// (measured: 0.30 mm at 0.34 Hz against 0.66 mm at 0.54 Hz intact).
TEST(Experiments, AblatingAvbWeakensForwardCrawling) {
  const nlohmann::json intact = run("crawl-neural.json");
  const nlohmann::json ablated = run("ablation-avb.json");
  EXPECT_EQ(ablated["ablated"], nlohmann::json::array({"AVB"}));
  EXPECT_GT(intact["distance_mm"].get<double>(), 0.3);
  EXPECT_LT(ablated["distance_mm"].get<double>(), 0.6 * intact["distance_mm"].get<double>());
  EXPECT_LT(ablated["frequency_hz"].get<double>(), 0.8 * intact["frequency_hz"].get<double>());
}

// In water (Gray & Hancock drag, no plate) the model needs no contact solve
// and the worm swims; its gait does not adapt: the head oscillator sets the
// frequency and the unit-to-unit delay the wavelength, in water as on agar
// (measured: 0.54 Hz and about 1.0 body length in both).
TEST(Experiments, SwimsInWaterWithoutAContactSolve) {
  const nlohmann::json water = run("swim.json");
  EXPECT_EQ(water["max_contacts"], 0);
  EXPECT_GT(water["displacement_mm"].get<double>(), 0.1);
  EXPECT_EQ(water["wave_direction"], 1.0);
}

// Crawling through an array of pillars (scenes/pillars.json): from the
// recorded node positions and the pillars' own geometry (not the solver's
// gaps), no node ever gets inside a pillar beyond the contact solver's
// tolerance (the floor's nodes go as deep, measured: 2.2 nm into pillars,
// 4.2 nm into the floor over 6 s), the body does press against pillars, and
// it gets through. Measured over 4 s: 0.67 mm along the start heading and
// 0.91 mm displacement (crawl-neural.json without pillars: 0.34 mm and
// 0.53 mm), a node on a pillar in 234 of the 401 frames.
TEST(Experiments, CrawlsThroughPillarsWithoutPassingThroughThem) {
  Scene scene = load_scene(fs::path(LOCKWORM_SCENES_DIR) / "pillars.json");
  scene.run.duration = 4.0;
  std::vector<physics::Obstacle> pillars;
  for (const physics::Obstacle& o : scene.physics.obstacles)
    if (o.kind == physics::ObstacleKind::pillar) pillars.push_back(o);
  ASSERT_GE(pillars.size(), 50u);
  const fs::path out = fs::path(::testing::TempDir()) / "lockworm-pillars";
  RunOptions options;
  options.backend = "hls";
  run_scene(scene, out, options);
  const nlohmann::json summary = nlohmann::json::parse(std::ifstream(out / "summary.json"));

  std::ifstream trajectory(out / "trajectory.csv");
  std::string line;
  std::getline(trajectory, line);  // header
  double deepest = 0.0;            // most negative node-to-pillar gap, m
  int frames = 0, frames_touching = 0;
  while (std::getline(trajectory, line)) {
    std::istringstream row(line);
    std::string cell;
    std::getline(row, cell, ',');  // time
    std::vector<double> xyz;
    while (std::getline(row, cell, ',')) xyz.push_back(std::stod(cell));
    bool touching = false;
    for (std::size_t i = 0; i + 2 < xyz.size(); i += 3)
      for (const physics::Obstacle& o : pillars) {
        const double gap = std::hypot(xyz[i] - o.x, xyz[i + 1] - o.y) - o.radius;
        deepest = std::min(deepest, gap);
        touching = touching || gap < 1e-7;  // within 0.1 um: resting on it
      }
    ++frames;
    frames_touching += touching ? 1 : 0;
  }
  fs::remove_all(out);
  const double distance = summary["distance_mm"].get<double>();
  std::printf("pillars: %.3f mm along the heading, %.3f mm displacement, deepest %.2g um, touching in %d of %d frames\n",
              distance, summary["displacement_mm"].get<double>(), 1e6 * deepest, frames_touching, frames);
  ASSERT_EQ(frames, 401);
  EXPECT_GT(deepest, -0.05e-6) << "a node went into a pillar";
  EXPECT_GT(frames_touching, frames / 5) << "the worm hardly touched the pillars";
  EXPECT_GT(distance, 0.3) << "no progress among the pillars";
}

}  // namespace
}  // namespace lockworm::run
