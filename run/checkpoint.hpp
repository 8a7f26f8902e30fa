// Checkpoints: the whole state of a run in one file, and the position of each
// output in the staging folder beside it, so that a resumed run ends
// byte-identical to an uninterrupted one. The file is CBOR (binary
// JSON; doubles stored exactly), written beside its final name and renamed,
// so it is always either the previous complete checkpoint or the new one.
// What goes in it is decided by the run loop (run/run.cpp); this file
// holds the encodings of the parts and the file handling.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "bridge/closed_loop.hpp"
#include "engine/backend.hpp"
#include "scene/scene.hpp"
#include "physics/model.hpp"

namespace lockworm::run {

// A checkpoint that cannot be read or does not fit the run: bad input, like
// a bad scene file.
class CheckpointError : public scene::SceneError {
 public:
  using scene::SceneError::SceneError;
};

// DIR.checkpoint, beside the output folder (DIR itself appears only at the
// end of a run).
std::filesystem::path checkpoint_path(const std::filesystem::path& out_dir);

nlohmann::json to_json(const physics::State& state);
// Checks the sizes against the model's node count (CheckpointError naming
// `what`, the file, otherwise).
physics::State state_from_json(const nlohmann::json& j, int node_count, const std::string& what);

nlohmann::json to_json(const bridge::LoopSnapshot& loop);
bridge::LoopSnapshot loop_from_json(const nlohmann::json& j);

nlohmann::json to_json(const engine::EngineSnapshot& engine);
engine::EngineSnapshot engine_from_json(const nlohmann::json& j);

// The staging folder of a run that writes checkpoints: DIR.checkpoint-outputs,
// beside its checkpoint. The outputs are written there as the run goes; a
// checkpoint names the folder and holds each output's position, so the folder
// outlives a stopped run (a run without checkpoints stages in DIR.partial,
// removed when it fails) and becomes DIR when the run, or its resume, ends.
std::filesystem::path checkpoint_outputs_path(const std::filesystem::path& out_dir);

// Writes FILE.partial, then renames it to FILE.
void write_checkpoint_file(const std::filesystem::path& file, const nlohmann::json& checkpoint);
// Reads and checks the format tag and version (CheckpointError naming the file).
nlohmann::json read_checkpoint_file(const std::filesystem::path& file);

}  // namespace lockworm::run
