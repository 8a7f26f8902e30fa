#include "bridge/stimuli.hpp"

namespace lockworm::bridge {

namespace {

// Centroid travel from one frame to the next along the earlier frame's body
// axis (tail -> head positive).
double axial_travel(const physics::MidlineFrame& from, const physics::MidlineFrame& to) {
  const Eigen::Vector2d centre = physics::wire_centroid(from.points);
  const Eigen::Vector2d axis = from.points.front() - centre;
  return axis.norm() > 0.0 ? (physics::wire_centroid(to.points) - centre).dot(axis.normalized()) : 0.0;
}

}  // namespace

const char* to_string(TouchStimulus::Kind kind) {
  switch (kind) {
    case TouchStimulus::Kind::gentle: return "touch";
    case TouchStimulus::Kind::harsh: return "harsh_touch";
    case TouchStimulus::Kind::tap: return "tap";
  }
  return "?";
}

neural::Mechanical touch_at(const std::vector<TouchStimulus>& touches, double t) {
  neural::Mechanical m;
  for (const TouchStimulus& s : touches) {
    if (t < s.time || t >= s.time + s.duration) continue;
    const bool anterior = s.position < 0.5;
    switch (s.kind) {
      case TouchStimulus::Kind::gentle: (anterior ? m.gentle_anterior_uN : m.gentle_posterior_uN) += s.force_uN; break;
      case TouchStimulus::Kind::harsh: (anterior ? m.harsh_anterior_uN : m.harsh_posterior_uN) += s.force_uN; break;
      case TouchStimulus::Kind::tap:
        m.gentle_anterior_uN += s.force_uN;
        m.gentle_posterior_uN += s.force_uN;
        break;
    }
  }
  return m;
}

double axial_speed(const std::vector<physics::MidlineFrame>& frames, double from, double to) {
  double travel = 0.0, first = -1.0, last = -1.0;
  const physics::MidlineFrame* previous = nullptr;
  for (const physics::MidlineFrame& f : frames) {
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

std::optional<double> reversal_latency(const std::vector<physics::MidlineFrame>& frames, double onset,
                                       double threshold_m) {
  double travel = 0.0, best = 0.0, best_time = onset;
  const physics::MidlineFrame* last = nullptr;
  for (const physics::MidlineFrame& f : frames) {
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

}  // namespace lockworm::bridge
