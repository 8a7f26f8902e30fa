// What a scene's components cost, and that an absent or idle one costs
// nothing: the same forward-crawling motor-circuit scene (hls backend,
// 25 x 4 body, 1 s) run whole through run::run_scene with one component
// changed at a time.
//  - base:        agar plate, no stimuli (no sensory channel)
//  - touch_later: a touch scheduled after the run ends (the channel exists,
//                 never fires)
//  - chemical:    an attractant source (the nose is sampled every step)
//  - liquid:      water instead of agar (no contact solve, drag instead)
//  - no_fem:      internal pressure off
// Each iteration simulates 1 s, so Time and CPU are per simulated second
// (CPU is the figure to read on a shared machine). Reproduce with
//   build/bin/lockworm-bench --benchmark_filter=SceneComponents
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "run/run.hpp"
#include "scene/scene.hpp"

namespace {

namespace fs = std::filesystem;

nlohmann::json base_scene() {
  return nlohmann::json::parse(R"({
    "worm": {"preset": "physiological", "rings": 25, "nodes_per_ring": 4, "lying_on": "left"},
    "driver": {"type": "neural", "circuit": "motor-circuit", "backend": "hls"},
    "run": {"duration_s": 1.0, "trajectory_every": 10}})");
}

const char* const kVariants[] = {"base", "touch_later", "chemical", "liquid", "no_fem"};

nlohmann::json variant(int k) {
  nlohmann::json s = base_scene();
  switch (k) {
    case 1: s["stimuli"] = {{{"type", "touch"}, {"time_s", 100.0}}}; break;
    case 2: s["stimuli"] = {{{"type", "chemical"}, {"at_mm", {2.0, 1.0}}}}; break;
    case 3: s["medium"] = {{"type", "liquid"}}; break;
    case 4: s["worm"]["fem"] = "off"; break;
    default: break;
  }
  return s;
}

void BM_SceneComponents(benchmark::State& st) {
  const int k = static_cast<int>(st.range(0));
  st.SetLabel(kVariants[k]);
  const lockworm::scene::Scene scene = lockworm::scene::parse_scene(variant(k), kVariants[k]);
  const fs::path out = fs::temp_directory_path() / ("lockworm-bench-scene-" + std::string(kVariants[k]));
  for (auto _ : st) lockworm::run::run_scene(scene, out);
  fs::remove_all(out);
}
BENCHMARK(BM_SceneComponents)->DenseRange(0, 4)->Iterations(3)->Unit(benchmark::kMillisecond);

}  // namespace
