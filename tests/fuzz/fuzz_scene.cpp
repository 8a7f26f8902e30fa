// The scene parser on arbitrary bytes: the file a user passes to lockworm run
// (JSON syntax, every section's keys, ranges and types, the registered
// stimulus kinds, media and presets). Seeds: the shipped scenes.
#include "scene/scene.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = lockworm::fuzz::write_input("scene.json", data, size);
  try {
    (void)lockworm::scene::load_scene(file);
  } catch (const lockworm::scene::SceneError&) {
    // The documented answer to a bad scene.
  }
  return 0;
}
