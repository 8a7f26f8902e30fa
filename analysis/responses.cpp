#include "analysis/responses.hpp"

namespace lockworm::analysis {

double axial_travel(const MidlineFrame& from, const MidlineFrame& to) {
  const Eigen::Vector2d centre = wire_centroid(from.points);
  const Eigen::Vector2d axis = from.points.front() - centre;
  return axis.norm() > 0.0 ? (wire_centroid(to.points) - centre).dot(axis.normalized()) : 0.0;
}

// A walk's frames may be gone once it moves on (a record read back from
// disk), so the previous frame is kept as a copy.
double axial_speed(const MidlineRecord& frames, double from, double to) {
  double travel = 0.0, first = -1.0, last = -1.0;
  MidlineFrame previous;
  bool started = false;
  frames.walk([&](const MidlineFrame& f) {
    if (f.time > to) return false;
    if (f.time < from || f.points.size() < 2) return true;
    if (started) {
      travel += axial_travel(previous, f);
    } else {
      first = f.time;
      started = true;
    }
    last = f.time;
    previous = f;
    return true;
  });
  return last > first ? travel / (last - first) : 0.0;
}

std::optional<double> reversal_latency(const MidlineRecord& frames, double onset, double threshold_m) {
  double travel = 0.0, best = 0.0, best_time = onset;
  MidlineFrame last;
  bool started = false;
  std::optional<double> latency;
  frames.walk([&](const MidlineFrame& f) {
    if (f.time < onset || f.points.size() < 2) return true;
    if (started) travel += axial_travel(last, f);
    last = f;
    started = true;
    if (travel > best || f.time == onset) {
      best = travel;
      best_time = f.time;
    }
    if (travel < best - threshold_m) {
      latency = best_time - onset;
      return false;
    }
    return true;
  });
  return latency;
}

}  // namespace lockworm::analysis
