// A checkpoint file on arbitrary bytes, read as lockworm resume reads it up
// to rebuilding the run: the CBOR document and its version, the scene it
// holds, and the body, loop and engine state. resume_run turns JSON type
// and key errors of those parts into CheckpointError ("damaged checkpoint"),
// so they are allowed here too. Seeds: checkpoints of the CLI's test scenes.
#include "run/checkpoint.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = lockworm::fuzz::write_input("run.checkpoint", data, size);
  try {
    const nlohmann::json j = lockworm::run::read_checkpoint_file(file);
    try {
      const lockworm::scene::Scene scene =
          lockworm::scene::parse_scene(j.at("scene"), j.at("scene_source").get<std::string>());
      const int nodes = lockworm::physics::Model::worm(scene.physics).node_count();
      (void)lockworm::run::state_from_json(j.at("state"), nodes, file.string());
      if (scene.neural.enabled) {
        (void)lockworm::run::loop_from_json(j.at("loop"));
        (void)lockworm::run::engine_from_json(j.at("engine"));
      }
    } catch (const nlohmann::json::exception&) {
      // resume_run's "damaged checkpoint".
    }
  } catch (const lockworm::scene::SceneError&) {
    // CheckpointError is a SceneError: the documented answer.
  }
  return 0;
}
