// The worm's 95 body-wall muscles, by their real names and places: the one
// list every stage uses (the body maps them onto its segments, the
// neuromuscular table names them, the report labels them). No Eigen here.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace lockworm::anatomy {

// Muscle quadrants: dorsal-left, dorsal-right, ventral-left, ventral-right.
enum class Quadrant : std::int8_t { none = -1, dl = 0, dr = 1, vl = 2, vr = 3 };

// The 95 body-wall muscles by their real names, in the order used by every
// theta vector: MDL01-24, MDR01-24, MVL01-23, MVR01-24 (MVL24 does not exist).
constexpr int kMuscleCount = 95;
const std::vector<std::string>& muscle_names();
int muscle_index(const std::string& name);  // -1 when unknown
Quadrant muscle_quadrant(int muscle);
int muscle_number(int muscle);               // 1..24 along the body, head first
// Each quadrant has 24 places along the body; the ventral-left has 23
// muscles (its 24th place is covered by MVL23).
constexpr int kMusclePlaces = 24;
int quadrant_muscle_count(Quadrant q);
int muscle_at(Quadrant q, int number);  // index of the muscle `number` (1..count) of quadrant q

}  // namespace lockworm::anatomy
