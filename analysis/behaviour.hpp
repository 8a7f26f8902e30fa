// Behaviour as a worm tracker scores it on the recorded midlines: reversals
// (the centroid travels tail-first), turns (the head meets the body: an
// omega turn, or crosses it: a delta turn, Broekmans et al. 2016) and the
// body's heading over time. One implementation for the run's summary, the
// report and the assays.
#pragma once

#include <string>
#include <vector>

#include "analysis/record.hpp"

namespace lockworm::analysis {

struct BehaviourOptions {
  // Travel along the body axis that counts as a change of direction: a
  // reversal starts at a maximum of the forward travel once the centroid
  // has gone back from it by this much, and ends at the next minimum once
  // it has gone forward from that by as much (the undulation alone does
  // not move the centroid back that far).
  double reversal_threshold_m = 20e-6;
  // Head to body distance, in body lengths, at which the head touches the
  // body (about one body width, 80 um of a 1 mm worm).
  double contact_body_lengths = 0.1;
  // Points from the head that are not "the body" for that contact (the
  // neck always lies next to the head): the first third of the midline.
  double contact_skip_fraction = 1.0 / 3.0;
  // How far before a turn's start and after its end the heading change is
  // read (s): outside the turn's own contortion.
  double turn_heading_margin_s = 1.0;
  double heading_every_s = 0.5;  // sampling of the heading series
};

struct Reversal {
  double start_s = 0.0;     // the frame of the forward travel's maximum
  double end_s = 0.0;       // the frame of the next minimum (the last frame if it never ends)
  double distance_m = 0.0;  // travelled tail-first
  bool ended = false;       // forward crawling resumed within the record
};

enum class TurnKind { omega, delta };
const char* to_string(TurnKind kind);

struct Turn {
  double start_s = 0.0;  // first frame of the head's contact with the body
  double end_s = 0.0;    // last frame of it
  TurnKind kind = TurnKind::omega;
  // Heading after the turn minus heading before it, (-180, 180] degrees,
  // counterclockwise seen from above positive.
  double angle_deg = 0.0;
};

struct HeadingSample {
  double time_s = 0.0;
  double heading_deg = 0.0;  // unwrapped: a full loop adds 360
};

struct Behaviour {
  std::vector<Reversal> reversals;
  std::vector<Turn> turns;
  std::vector<HeadingSample> heading;
};

// The body's heading in one frame (radians, atan2 convention): the
// direction from the centroid of the posterior half of the midline to that
// of the anterior half, which the head's own sweeps barely move.
double body_heading(const MidlineFrame& frame);

// Throws std::invalid_argument for options out of range (a threshold <= 0,
// a fraction outside [0, 1), a sampling period <= 0).
Behaviour score_behaviour(const MidlineRecord& record, const BehaviourOptions& options = {});

}  // namespace lockworm::analysis
