#include "run/wcon.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace lockworm::run {

std::vector<Eigen::Vector2d> resample_midline(const std::vector<Eigen::Vector2d>& midline, int points) {
  if (midline.size() < 2 || points < 2) throw std::invalid_argument("resample_midline: needs >= 2 points in and out");
  std::vector<double> arc{0.0};
  for (std::size_t i = 1; i < midline.size(); ++i) arc.push_back(arc.back() + (midline[i] - midline[i - 1]).norm());
  std::vector<Eigen::Vector2d> out;
  std::size_t seg = 1;
  for (int k = 0; k < points; ++k) {
    const double s = arc.back() * k / (points - 1);
    while (seg + 1 < arc.size() && arc[seg] < s) ++seg;
    const double len = arc[seg] - arc[seg - 1];
    const double f = len > 0.0 ? std::clamp((s - arc[seg - 1]) / len, 0.0, 1.0) : 0.0;
    out.push_back(midline[seg - 1] + f * (midline[seg] - midline[seg - 1]));
  }
  out.back() = midline.back();
  return out;
}

namespace {

// Fixed decimals: the same frames give the same bytes, and 0.1 um is far
// below what the body model resolves.
void put(std::ostream& out, double value, const char* format) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, format, value);
  out.write(buf, n);
}

// One of the track's arrays, x (axis 0) or y (axis 1): a midline per frame.
void put_axis(std::ostream& out, const analysis::MidlineRecord& frames, int points, int axis) {
  out << '[';
  bool first = true;
  frames.walk([&](const analysis::MidlineFrame& f) {
    const std::vector<Eigen::Vector2d> m = resample_midline(f.points, points);
    if (!first) out << ",\n  ";
    first = false;
    out << '[';
    for (int k = 0; k < points; ++k) {
      if (k > 0) out << ',';
      put(out, 1e3 * m[static_cast<std::size_t>(k)][axis], "%.4f");
    }
    out << ']';
    return true;
  });
  out << ']';
}

}  // namespace

// Written straight to the file, array by array, walking the record once per
// array: a long run's midlines as text are several times their size in
// memory, and the record itself is read back from disk.
void write_wcon(const std::filesystem::path& file, const analysis::MidlineRecord& frames,
                const std::string& scene, int points) {
  const nlohmann::json units = {{"t", "s"}, {"x", "mm"}, {"y", "mm"}};
  const nlohmann::json metadata = {{"software", {{"name", "lockworm"}, {"settings", scene}}},
                                   {"comment", "simulated; midline head first, " + std::to_string(points) +
                                                   " points equally spaced in arc length"}};
  std::ofstream out(file, std::ios::binary);
  out << "{\n\"units\": " << units.dump() << ",\n\"metadata\": " << metadata.dump()
      << ",\n\"data\": [{\"id\": \"1\",\n\"t\": [";
  bool first = true;
  frames.walk([&](const analysis::MidlineFrame& f) {
    if (!first) out << ',';
    first = false;
    put(out, f.time, "%.6f");
    return true;
  });
  out << "],\n\"x\": ";
  put_axis(out, frames, points, 0);
  out << ",\n\"y\": ";
  put_axis(out, frames, points, 1);
  out << "}]\n}\n";
  out.close();
  if (!out) throw std::runtime_error(file.string() + ": write failed");
}

}  // namespace lockworm::run
