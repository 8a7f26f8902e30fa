// The media a scene's `medium.type` can name, each one entry of
// medium_kinds() that reads its keys into the physics parameters (the
// schema is in docs/scene.md). Adding a medium adds an entry.
#pragma once

#include <vector>

#include "physics/params.hpp"
#include "scene/reader.hpp"

namespace lockworm::scene {

struct MediumKind {
  const char* type;
  void (*read)(Reader& medium, physics::ModelParams& params);
};
const std::vector<MediumKind>& medium_kinds();

// Reads the scene's `medium` object: its "type" (default agar), then its keys.
void read_medium(Reader& medium, physics::ModelParams& params);

}  // namespace lockworm::scene
