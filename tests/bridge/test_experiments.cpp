// The example experiments of scenes/, run end to end through run_scene on
// the hls backend (bit-identical to rtl, tests/neural/test_closed_loop.cpp),
// each checked for the effect it exists to show.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "bridge/run.hpp"
#include "bridge/scene.hpp"

namespace lockworm::bridge {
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

}  // namespace
}  // namespace lockworm::bridge
