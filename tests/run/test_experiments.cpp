// The example experiments of scenes/, run end to end through run_scene on
// the hls backend (bit-identical to rtl, tests/bridge/test_closed_loop.cpp),
// each checked for the effect it exists to show.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>
#include <unistd.h>

#include "run/run.hpp"
#include "scene/scene.hpp"

namespace lockworm::run {

using namespace lockworm::scene;
using namespace lockworm::stimuli;
using namespace lockworm::analysis;

namespace {

namespace fs = std::filesystem;

// settings as `lockworm run --set`.
nlohmann::json run(const std::string& scene_name, const std::vector<std::string>& settings = {},
                   const std::string& backend = "hls") {
  const Scene scene = load_scene(fs::path(LOCKWORM_SCENES_DIR) / scene_name, settings);
  // One folder per test and process: two tests (or two build trees' ctest)
  // may run the same scene at once.
  const fs::path out = fs::path(::testing::TempDir()) /
                       ("lockworm-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                        "-" + std::to_string(::getpid()) + "-" + scene_name);
  RunOptions options;
  options.backend = backend;
  run_scene(scene, out, options);
  nlohmann::json summary = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  std::string changes = backend;
  for (const std::string& s : settings) changes += " " + s;
  std::printf("%s (%s): %.3f mm, %.3f Hz, wavelength %.2f, speed %.4f mm/s\n", scene_name.c_str(), changes.c_str(),
              summary["distance_mm"].get<double>(), summary["frequency_hz"].get<double>(),
              summary["wavelength_body_lengths"].get<double>(), summary["speed_mm_per_s"].get<double>());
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

// Chalfie et al. 1985: without AVB (and PVC) forward crawling is weak.
// Here it is lost: without AVB's gap drive the B-type neurons never reach
// their bistable band, and nothing else drives them (measured: 0.00 mm
// against 0.72 mm intact). The bounds hold for weak and for lost.
TEST(Experiments, AblatingAvbWeakensForwardCrawling) {
  const nlohmann::json intact = run("crawl-neural.json");
  const nlohmann::json ablated = run("ablation-avb.json");
  EXPECT_EQ(ablated["ablated"], nlohmann::json::array({"AVB"}));
  EXPECT_GT(intact["distance_mm"].get<double>(), 0.3);
  EXPECT_LT(ablated["distance_mm"].get<double>(), 0.6 * intact["distance_mm"].get<double>());
  EXPECT_LT(ablated["frequency_hz"].get<double>(), 0.8 * intact["frequency_hz"].get<double>());
}

// The other ablations of Chalfie et al. 1985, each against the intact worm
// (direction and ratio). Without the B-type motor neurons (DB, VB) forward
// movement fails and backward remains; without the A-type (DA, VA) the
// reverse. Measured on hls: intact forward 0.733 mm in 6 s, backward
// -0.543 mm; without DB/VB forward 0.000 mm and backward -0.543 mm;
// without DA/VA backward 0.000 mm and forward 0.736 mm.
// Runs the forward and the backward crawl intact and with `ablate`; the
// direction `lost_scene` crawls must be gone, the other kept at 80 % or more.
void expect_one_direction_lost(const std::string& ablate, const std::string& lost_scene,
                               const std::string& kept_scene) {
  const std::string setting = "driver.ablate=" + ablate;
  const nlohmann::json lost = run(lost_scene), lost_ablated = run(lost_scene, {setting});
  const nlohmann::json kept = run(kept_scene), kept_ablated = run(kept_scene, {setting});
  ASSERT_GT(std::abs(lost["distance_mm"].get<double>()), 0.3);
  ASSERT_GT(std::abs(kept["distance_mm"].get<double>()), 0.3);
  EXPECT_LT(std::abs(lost_ablated["distance_mm"].get<double>()), 0.1 * std::abs(lost["distance_mm"].get<double>()));
  EXPECT_GT(kept_ablated["distance_mm"].get<double>() / kept["distance_mm"].get<double>(), 0.8);
  EXPECT_EQ(kept_ablated["wave_direction"], kept["wave_direction"]);
}

TEST(Experiments, AblatingTheBTypesStopsForwardButNotBackward) {
  expect_one_direction_lost(R"(["DB","VB"])", "crawl-neural.json", "reverse-neural.json");
}

TEST(Experiments, AblatingTheATypesStopsBackwardButNotForward) {
  expect_one_direction_lost(R"(["DA","VA"])", "reverse-neural.json", "crawl-neural.json");
}

// Chalfie et al. 1985: without AVA (with AVD and AVE) backward movement is
// weak. Here it is lost, as forward is without AVB: AVA's gap drive is what
// brings the A-type neurons into their band (measured: 0.000 mm against
// -0.544 mm intact).
TEST(Experiments, AblatingAvaWeakensBackwardCrawling) {
  const nlohmann::json intact = run("reverse-neural.json");
  const nlohmann::json ablated = run("reverse-neural.json", {R"(driver.ablate=["AVA"])"});
  EXPECT_EQ(ablated["ablated"], nlohmann::json::array({"AVA"}));
  ASSERT_LT(intact["distance_mm"].get<double>(), -0.3);
  EXPECT_LT(ablated["distance_mm"].get<double>() / intact["distance_mm"].get<double>(), 0.4);
}

// Chalfie et al. 1985: the anterior touch response runs through AVD. With
// AVD ablated the touch no longer reverses the worm; ALM and AVM still
// inhibit AVB, so it stops. Measured on hls (touch-anterior.json, 2 uN at
// 4 s): intact, reversal after 0.10 s at -0.110 mm/s; without AVD, no
// reversal and +0.005 mm/s during the touch (0.137 before).
TEST(Experiments, AblatingAvdRemovesTheAnteriorTouchReversal) {
  const nlohmann::json intact = run("touch-anterior.json");
  const nlohmann::json ablated = run("touch-anterior.json", {R"(driver.ablate=["AVD"])"});
  const auto& before = intact["stimuli"]["responses"][0];
  const auto& after = ablated["stimuli"]["responses"][0];
  ASSERT_FALSE(before["reversal_latency_s"].is_null());
  EXPECT_TRUE(after["reversal_latency_s"].is_null());
  EXPECT_TRUE(ablated["behaviour"]["reversals"].empty());
  EXPECT_GT(after["speed_during_mm_per_s"].get<double>(), -0.02);
  EXPECT_LT(after["speed_during_mm_per_s"].get<double>(), 0.5 * after["speed_before_mm_per_s"].get<double>());
}

// In water (Gray & Hancock drag, no plate) the model needs no contact solve
// and the worm swims. The gait adapts, from the one circuit and parameter
// set, with only the medium changed (crawl-neural.json: BBC 2012's agar
// drag; swim.json: water): frequency and wavelength both fall from water to
// agar, as Fang-Yen et al. 2010 measured (swimming about 1.7-2 Hz and 1.5
// body lengths, crawling 0.3-0.5 Hz and 0.65). Measured here on hls:
// water 1.93 Hz, 1.77 BL; agar 0.92 Hz, 0.61 BL (docs/locomotion.md). The
// agar frequency is above the published band, so its bound is the ratio.
TEST(Experiments, GaitAdaptsFromWaterToAgar) {
  const nlohmann::json water = run("swim.json");
  const nlohmann::json agar = run("crawl-neural.json");
  EXPECT_EQ(water["max_contacts"], 0);
  EXPECT_GT(water["displacement_mm"].get<double>(), 0.1);
  EXPECT_EQ(water["wave_direction"], 1.0);
  EXPECT_EQ(agar["wave_direction"], 1.0);
  EXPECT_GT(agar["speed_mm_per_s"].get<double>(), 0.05);
  const double fw = water["frequency_hz"].get<double>(), fa = agar["frequency_hz"].get<double>();
  const double lw = water["wavelength_body_lengths"].get<double>(), la = agar["wavelength_body_lengths"].get<double>();
  EXPECT_GT(fw, 1.5);
  EXPECT_LT(fw, 2.5);
  EXPECT_GT(lw, 1.2);
  EXPECT_LT(lw, 2.0);
  EXPECT_GT(la, 0.45);
  EXPECT_LT(la, 0.85);
  EXPECT_GT(fw / fa, 1.8) << "the frequency does not fall enough from water to agar";
  EXPECT_GT(lw / la, 2.0) << "the wavelength does not fall enough from water to agar";
}

// Crawling through an array of pillars (scenes/pillars.json): from the
// recorded node positions and the pillars' own geometry (not the solver's
// gaps), no node ever gets inside a pillar beyond the contact solver's
// tolerance (measured: 0.6 nm into pillars over 4 s), the body does press
// against pillars, and it gets through. Measured over 4 s at the scene's
// 4 ms physics step: 0.335 mm along the start heading and 0.336 mm
// displacement, a node on a pillar in 54 of the 201 frames (at 2 ms:
// 0.333 and 0.334 mm, 111 of 401 frames; crawl-neural.json without pillars
// 0.475 and 0.479 mm).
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
  // One frame at the start and one every trajectory_every physics steps.
  ASSERT_EQ(frames, 1 + std::lround(scene.run.duration / (scene.physics.dt * scene.run.trajectory_every)));
  EXPECT_GT(deepest, -0.05e-6) << "a node went into a pillar";
  EXPECT_GT(frames_touching, frames / 5) << "the worm hardly touched the pillars";
  EXPECT_GT(distance, 0.3) << "no progress among the pillars";
}

// Converged numerics (issue 15 item 5; docs/locomotion.md, "Converged
// numerics"): the gait's frequency, wavelength and speed change by less than
// 10 % when the numerics are refined, each refinement the reference for the
// default: twice the rings, half the step (driver.neural_dt_s halved and
// solver.dt_s, 4 ms under the 1 ms neural step on agar, brought down to it:
// halving only the physics step leaves the neural dynamics' discretisation
// as it was), and the float backend against the
// fixed-point hls. Full 6 s runs as in the table there: 4 s runs move the
// default's own figures by 3-6 % (0.876 Hz against 0.922) and put twice
// the rings 11 % off in frequency, so the measure is not stable that short.
void expect_gait_within(const nlohmann::json& reference, const nlohmann::json& run, double bound,
                        const std::vector<std::string>& keys, const std::string& what) {
  for (const std::string& key : keys) {
    const double r = reference[key].get<double>(), x = run[key].get<double>();
    ASSERT_NE(r, 0.0) << key << " of the reference";
    EXPECT_LT(std::abs(x - r) / std::abs(r), bound) << what << ": " << key << " " << x << " against " << r;
  }
}

const std::vector<std::string> kGait = {"frequency_hz", "wavelength_body_lengths", "speed_mm_per_s"};

TEST(Convergence, AgarCrawlHoldsAtHalfTheStepAndOnFloat) {
  const nlohmann::json base = run("crawl-neural.json");
  EXPECT_EQ(base["wave_direction"], 1.0);
  expect_gait_within(run("crawl-neural.json", {"solver.dt_s=0.0005", "driver.neural_dt_s=0.0005"}), base, 0.1, kGait,
                     "half the step");
  expect_gait_within(run("crawl-neural.json", {}, "float"), base, 0.1, kGait, "float against hls");
}

// Four neural steps per physics step, the agar scenes' default: the body is
// stepped at 4 ms on the mean theta of the four 1 ms neural intervals
// (docs/bridge.md). Against one physics step per neural step the gait holds
// (measured: frequency -2.3 %, wavelength 0.0 %, speed -3.4 %); in water a
// shared step does not (at 2 ms: wavelength +12 %, speed -15 %:
// docs/performance.md), so the swim keeps one step.
TEST(Convergence, AgarCrawlHoldsWithFourNeuralStepsPerPhysicsStep) {
  const nlohmann::json base = run("crawl-neural.json");
  ASSERT_EQ(base["steps"].get<double>() * 4, base["neural_steps"].get<double>()) << "crawl-neural.json shares its physics step";
  expect_gait_within(run("crawl-neural.json", {"solver.dt_s=0.001"}), base, 0.05, kGait,
                     "a 4 ms physics step under the 1 ms neural step");
}

// The spring constants are per length of body (physics/params.hpp,
// kReferenceRings); before they were, the swimming gait, whose time is the
// muscle springs' damping, ran 20 % faster on 50 rings.
TEST(Convergence, SwimmingHoldsWithTwiceTheRings) {
  expect_gait_within(run("swim.json", {"worm.rings=50"}), run("swim.json"), 0.1, kGait, "twice the rings");
}

// On agar frequency and wavelength hold with twice the rings (measured
// against the 50-ring run, at the scene's 4 ms physics step: 6.0 % and
// 5.4 %; at 2 ms 9.7 % and 9.2 %), the speed does not converge: the agar gait's
// mid-body units drop a cycle in some runs and not in others, and which it
// does changes with the rings as with a 1 % change of command_mV, so the
// speed falls into two clusters over 25..100 rings (docs/locomotion.md).
// At 4 ms the two runs happen to land 9.3 % apart (2 ms: 7.8 %, 1 ms:
// 11.0 %): the
// speed bound is the next test, disabled until the gait is phase-locked
// along the body, not while it passes by which cluster a run falls in.
TEST(Convergence, AgarCrawlFrequencyAndWavelengthHoldWithTwiceTheRings) {
  expect_gait_within(run("crawl-neural.json", {"worm.rings=50"}), run("crawl-neural.json"), 0.1,
                     {"frequency_hz", "wavelength_body_lengths"}, "twice the rings");
}

TEST(Convergence, DISABLED_AgarCrawlSpeedHoldsWithTwiceTheRings) {
  expect_gait_within(run("crawl-neural.json", {"worm.rings=50"}), run("crawl-neural.json"), 0.1, {"speed_mm_per_s"},
                     "twice the rings");
}

}  // namespace
}  // namespace lockworm::run
