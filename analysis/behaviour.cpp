#include "analysis/behaviour.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "analysis/responses.hpp"

namespace lockworm::analysis {

namespace {

constexpr double kPi = std::numbers::pi;

double wrap(double radians) {  // to (-pi, pi]
  double a = std::remainder(radians, 2.0 * kPi);
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

double length(const std::vector<Eigen::Vector2d>& p) {
  double l = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Whether the open segments ab and cd cross (touching ends do not count).
bool segments_cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    const Eigen::Vector2d& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0));
}

enum class Contact { none, touching, crossing };

// Where the head is against the rest of the body in one frame.
Contact head_contact(const MidlineFrame& f, const BehaviourOptions& o) {
  const std::vector<Eigen::Vector2d>& p = f.points;
  const std::size_t n = p.size();
  const auto first_body = static_cast<std::size_t>(std::ceil(o.contact_skip_fraction * static_cast<double>(n - 1)));
  // The head third crosses the body: a delta turn's loop.
  for (std::size_t i = 1; i < first_body && i < n; ++i)
    for (std::size_t j = std::max(first_body, i + 2); j < n; ++j)
      if (segments_cross(p[i - 1], p[i], p[j - 1], p[j])) return Contact::crossing;
  const double reach = o.contact_body_lengths * length(p);
  for (std::size_t j = first_body; j < n; ++j)
    if ((p[j] - p.front()).norm() < reach) return Contact::touching;
  return Contact::none;
}

// The centroid's forward travel and the unwrapped heading, frame by frame.
struct Odometer {
  double travel = 0.0;   // m along the body axis, forward positive
  double heading = 0.0;  // rad, unwrapped
  bool started = false;
  MidlineFrame previous;
  double previous_heading = 0.0;  // body_heading(previous), wrapped
  void add(const MidlineFrame& f) {
    const double h = body_heading(f);
    if (started) {
      travel += axial_travel(previous, f);
      heading += wrap(h - previous_heading);
    } else {
      heading = h;
      started = true;
    }
    previous = f;
    previous_heading = h;
  }
};

}  // namespace

const char* to_string(TurnKind kind) { return kind == TurnKind::omega ? "omega" : "delta"; }

double body_heading(const MidlineFrame& frame) {
  const std::vector<Eigen::Vector2d>& p = frame.points;
  const std::size_t half = p.size() / 2;
  const std::vector<Eigen::Vector2d> front(p.begin(), p.begin() + static_cast<std::ptrdiff_t>(half + 1));
  const std::vector<Eigen::Vector2d> back(p.begin() + static_cast<std::ptrdiff_t>(half), p.end());
  const Eigen::Vector2d axis = wire_centroid(front) - wire_centroid(back);
  return std::atan2(axis.y(), axis.x());
}

Behaviour score_behaviour(const MidlineRecord& record, const BehaviourOptions& o) {
  if (!(o.reversal_threshold_m > 0.0) || !(o.contact_body_lengths > 0.0) || !(o.heading_every_s > 0.0) ||
      !(o.turn_heading_margin_s >= 0.0) || !(o.contact_skip_fraction >= 0.0 && o.contact_skip_fraction < 1.0))
    throw std::invalid_argument("behaviour options out of range");
  Behaviour b;

  // Pass 1: reversals from the forward travel, turns from the head's
  // contact, the heading series.
  Odometer odo;
  double extreme = 0.0, extreme_time = 0.0, first_time = 0.0;
  bool reversing = false;
  std::optional<Turn> turn;
  long samples = 0;
  double last_time = 0.0;
  const auto close_turn = [&] {
    if (turn) b.turns.push_back(*turn);
    turn.reset();
  };
  record.walk([&](const MidlineFrame& f) {
    if (f.points.size() < 3) return true;
    if (!odo.started) extreme_time = first_time = f.time;
    odo.add(f);
    const double travel = odo.travel;
    // Samples at t0 + k every_s: the first frame at or after each.
    if (f.time >= first_time + static_cast<double>(samples) * o.heading_every_s - 1e-12) {
      b.heading.push_back({f.time, odo.heading * 180.0 / kPi});
      while (first_time + static_cast<double>(samples) * o.heading_every_s <= f.time + 1e-12) ++samples;
    }
    if (!reversing) {
      if (travel >= extreme) {
        extreme = travel;
        extreme_time = f.time;
      } else if (travel < extreme - o.reversal_threshold_m) {
        b.reversals.push_back({extreme_time, f.time, extreme - travel, false});  // ends here so far
        reversing = true;
        extreme = travel;
        extreme_time = f.time;
      }
    } else {
      Reversal& r = b.reversals.back();
      if (travel <= extreme) {
        r.distance_m += extreme - travel;
        extreme = travel;
        r.end_s = extreme_time = f.time;
      } else if (travel > extreme + o.reversal_threshold_m) {
        reversing = false;
        r.ended = true;
        extreme = travel;
        extreme_time = f.time;
      }
    }
    last_time = f.time;
    const Contact c = head_contact(f, o);
    if (c == Contact::none) {
      close_turn();
    } else {
      if (!turn) turn = Turn{f.time, f.time, TurnKind::omega, 0.0};
      turn->end_s = f.time;
      if (c == Contact::crossing) turn->kind = TurnKind::delta;
    }
    return true;
  });
  close_turn();
  if (reversing) b.reversals.back().end_s = last_time;

  // Pass 2: each turn's change of heading, read outside the turn.
  if (!b.turns.empty()) {
    std::vector<std::optional<double>> before(b.turns.size()), after(b.turns.size());
    std::vector<bool> after_done(b.turns.size(), false);
    Odometer again;
    record.walk([&](const MidlineFrame& f) {
      if (f.points.size() < 3) return true;
      again.add(f);
      const double heading = again.heading;
      for (std::size_t i = 0; i < b.turns.size(); ++i) {
        // The last heading at or before start - margin (else the first
        // frame's), the first at or after end + margin (else the last's).
        if (f.time <= b.turns[i].start_s - o.turn_heading_margin_s || !before[i]) before[i] = heading;
        if (!after_done[i]) {
          after[i] = heading;
          after_done[i] = f.time >= b.turns[i].end_s + o.turn_heading_margin_s;
        }
      }
      return true;
    });
    for (std::size_t i = 0; i < b.turns.size(); ++i)
      b.turns[i].angle_deg = wrap(*after[i] - *before[i]) * 180.0 / kPi;
  }
  return b;
}

}  // namespace lockworm::analysis
