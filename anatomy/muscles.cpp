#include "anatomy/muscles.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

namespace lockworm::anatomy {

namespace {

constexpr int kMusclesPerQuadrant = 24;
constexpr int kVentralLeftMuscles = 23;

// First index of each quadrant in the 95-muscle order.
constexpr std::array<int, 4> kQuadrantStart = {0, 24, 48, 71};
constexpr std::array<const char*, 4> kQuadrantPrefix = {"MDL", "MDR", "MVL", "MVR"};

int quadrant_size(int q) { return q == static_cast<int>(Quadrant::vl) ? kVentralLeftMuscles : kMusclesPerQuadrant; }

}  // namespace

const std::vector<std::string>& muscle_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (int q = 0; q < 4; ++q)
      for (int k = 1; k <= quadrant_size(q); ++k) {
        std::string n = kQuadrantPrefix[static_cast<std::size_t>(q)];
        if (k < 10) n += '0';
        n += std::to_string(k);
        out.push_back(n);
      }
    return out;
  }();
  return names;
}

int muscle_index(const std::string& name) {
  const auto& names = muscle_names();
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

Quadrant muscle_quadrant(int muscle) {
  if (muscle < 0 || muscle >= kMuscleCount) throw std::out_of_range("muscle index " + std::to_string(muscle));
  int q = 3;
  while (muscle < kQuadrantStart[static_cast<std::size_t>(q)]) --q;
  return static_cast<Quadrant>(q);
}

int muscle_number(int muscle) {
  const int q = static_cast<int>(muscle_quadrant(muscle));
  return muscle - kQuadrantStart[static_cast<std::size_t>(q)] + 1;
}

int quadrant_muscle_count(Quadrant q) { return quadrant_size(static_cast<int>(q)); }

int muscle_at(Quadrant q, int number) {
  return kQuadrantStart[static_cast<std::size_t>(static_cast<int>(q))] + number - 1;
}

}  // namespace lockworm::anatomy
