// What the studies (study/tradeoffs.cpp, study/gait.cpp) share in reading
// their scene and writing their outputs.
#pragma once

#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <vector>

#include "scene/scene.hpp"

namespace lockworm::study {

// The --scene option's file, which must be a neural scene; throws
// StudyError naming the option (study: "the study", "the sweep").
scene::Scene load_neural_scene(const std::filesystem::path& file, const std::string& study);

// Throws StudyError naming --duration unless seconds is a positive number.
void require_positive_duration(double seconds);

// Throws StudyError naming the first output whose folder does not exist.
void require_output_folders(std::initializer_list<std::filesystem::path> outputs);

// The run.trajectory_every setting that records a frame every `seconds` of
// the scene (as changed by `settings`), whatever its physics step.
std::string trajectory_every_setting(const std::filesystem::path& scene, const std::vector<std::string>& settings,
                                     double seconds);

// Opens the CSV and writes its header line (6 significant digits after it);
// throws StudyError("--csv: cannot write ...").
std::ofstream open_csv(const std::filesystem::path& file, const std::vector<std::string>& columns);

}  // namespace lockworm::study
