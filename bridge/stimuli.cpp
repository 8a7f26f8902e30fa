#include "bridge/stimuli.hpp"

namespace lockworm::bridge {

TouchForce touch_at(const std::vector<TouchStimulus>& touches, double t) {
  TouchForce f;
  for (const TouchStimulus& s : touches) {
    if (t < s.time || t >= s.time + s.duration) continue;
    (s.position < 0.5 ? f.anterior_uN : f.posterior_uN) += s.force_uN;
  }
  return f;
}

std::optional<double> reversal_latency(const std::vector<physics::MidlineFrame>& frames, double onset,
                                       double threshold_m) {
  double travel = 0.0, best = 0.0, best_time = onset;
  const physics::MidlineFrame* last = nullptr;
  for (const physics::MidlineFrame& f : frames) {
    if (f.time < onset || f.points.size() < 2) continue;
    if (last) {
      const Eigen::Vector2d from = physics::wire_centroid(last->points);
      const Eigen::Vector2d axis = last->points.front() - from;  // tail -> head
      if (axis.norm() > 0.0) travel += (physics::wire_centroid(f.points) - from).dot(axis.normalized());
    }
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
