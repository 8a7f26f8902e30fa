#include "analysis/responses.hpp"

namespace lockworm::analysis {

namespace {

// Centroid travel from one frame to the next along the earlier frame's body
// axis (tail -> head positive).
double axial_travel(const MidlineFrame& from, const MidlineFrame& to) {
  const Eigen::Vector2d centre = wire_centroid(from.points);
  const Eigen::Vector2d axis = from.points.front() - centre;
  return axis.norm() > 0.0 ? (wire_centroid(to.points) - centre).dot(axis.normalized()) : 0.0;
}

}  // namespace

double axial_speed(const std::vector<MidlineFrame>& frames, double from, double to) {
  double travel = 0.0, first = -1.0, last = -1.0;
  const MidlineFrame* previous = nullptr;
  for (const MidlineFrame& f : frames) {
    if (f.time < from || f.time > to || f.points.size() < 2) continue;
    if (previous) {
      travel += axial_travel(*previous, f);
    } else {
      first = f.time;
    }
    last = f.time;
    previous = &f;
  }
  return last > first ? travel / (last - first) : 0.0;
}

std::optional<double> reversal_latency(const std::vector<MidlineFrame>& frames, double onset,
                                       double threshold_m) {
  double travel = 0.0, best = 0.0, best_time = onset;
  const MidlineFrame* last = nullptr;
  for (const MidlineFrame& f : frames) {
    if (f.time < onset || f.points.size() < 2) continue;
    if (last) travel += axial_travel(*last, f);
    last = &f;
    if (travel > best || f.time == onset) {
      best = travel;
      best_time = f.time;
    }
    if (travel < best - threshold_m) return best_time - onset;
  }
  return std::nullopt;
}

}  // namespace lockworm::analysis
