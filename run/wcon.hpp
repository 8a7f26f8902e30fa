// The body midline over time in WCON, the Worm tracker Commons Object
// Notation (Javer et al. 2018, Nature Methods 15:645; JSON with declared
// units), so that worm-tracking tools read a simulated worm like a filmed
// one: one track, each frame's midline resampled to `points` equally spaced
// points along its arc length, head first, in mm.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "analysis/record.hpp"

namespace lockworm::run {

// The midline resampled to `points` points equally spaced in arc length,
// first and last points kept.
std::vector<Eigen::Vector2d> resample_midline(const std::vector<Eigen::Vector2d>& midline, int points);

// Writes `file` (WCON 1.0: units, data with id, t, x, y; metadata naming the
// software). Positions are rounded to 0.1 um, so the file is compact and its
// bytes depend only on the frames.
void write_wcon(const std::filesystem::path& file, const analysis::MidlineRecord& frames,
                const std::string& scene, int points = 49);

}  // namespace lockworm::run
