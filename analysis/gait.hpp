// Gait metrics from the body's midline over time, the way a worm tracker
// reads a filmed worm: displacement along the initial heading, speed, the
// undulation frequency and the body wavelength.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "physics/model.hpp"

namespace lockworm::analysis {

// One sampled frame: the midline from head (first) to tail (last), in the
// floor plane (x, y), metres.
struct MidlineFrame {
  double time = 0.0;
  std::vector<Eigen::Vector2d> points;
};

struct GaitMetrics {
  double distance_m = 0.0;              // centroid displacement along the initial heading, forward positive
  double speed_m_per_s = 0.0;           // distance / elapsed time
  double frequency_hz = 0.0;            // dominant undulation frequency of mid-body curvature; 0 if none
  double wavelength_body_lengths = 0.0; // body wave wavelength over body length; 0 if no wave
  double wave_direction = 0.0;          // +1 wave travels head->tail (forward crawl), -1 tail->head, 0 unknown
};

// heading: the initial head direction in the floor plane (tail->head at the
// first frame); it is normalised, so any non-zero length will do.
// The centroid is the arc-length weighted one (a uniform wire's centre of
// mass), which unlike the mean of the points is insensitive to their spacing.
// frequency_hz, wavelength_body_lengths and wave_direction stay 0 when the
// mid-body curvature has no tone of at least 1e-3 / body length amplitude,
// 1.5 periods in the record and significance over white noise; wavelength and
// direction also stay 0 for a wave that does not travel (standing, in phase).
// Frames may be unevenly spaced in time.
// Throws std::invalid_argument for fewer than 2 frames, frames of unequal or
// fewer than 3 points, non-increasing or non-finite times, non-finite points,
// a midline of zero length, or a zero or non-finite heading.
// Arc-length weighted centroid of a midline: the centre of mass of a
// uniform wire along it (needs >= 2 points of non-zero total length).
Eigen::Vector2d wire_centroid(const std::vector<Eigen::Vector2d>& points);

// The body's midline in the floor plane at the state's time: the ring
// centres, head first.
MidlineFrame midline(const physics::Model& model, const physics::State& state);

GaitMetrics measure_gait(const std::vector<MidlineFrame>& frames, const Eigen::Vector2d& heading);

// A run's gait, measured window by window so that memory does not grow with
// the run's length: the record is cut into equal windows of at most
// window_s (a record no longer than that is one window, and gives exactly
// what measure_gait gives), each window is measured as above from at most
// kMaxGaitWindowFrames of its frames (every k-th frame when it holds more),
// and frequency and wavelength are the means over the windows that show
// them, weighted by the windows' durations; the direction is the weighted
// majority. Distance and speed are from the first and last frames.
// Throws what measure_gait throws, and std::invalid_argument for a
// non-positive window.
inline constexpr double kGaitWindowSeconds = 20.0;
inline constexpr std::size_t kMaxGaitWindowFrames = 4096;
class MidlineRecord;
GaitMetrics measure_gait_in_windows(const MidlineRecord& record, const Eigen::Vector2d& heading,
                                    double window_s = kGaitWindowSeconds);

// Signed curvature (1/m) at each interior midline point (size points - 2):
// positive where the midline, followed from head to tail, turns
// counterclockwise seen from above (+z). It is the turning angle between the
// two adjacent segments over their mean length; empty for fewer than 3
// points, 0 at a point next to a zero-length segment.
std::vector<double> midline_curvature(const std::vector<Eigen::Vector2d>& points);

// One row of the report's kymograph: the midline curvature times the body
// length at every ring of the worm at positions x (3 per node), head first,
// signed towards the body side that faces along the floor (dorsal for a worm
// lying on its left or right side, its left for one on its belly), so the
// dorsoventral wave keeps its sign whichever way the worm heads. A ring's side
// is read off its own surface nodes, as physics/body.cpp places them; the end
// rings copy their neighbours. Empty for a body of fewer than 3 rings.
std::vector<double> side_curvature(const physics::Model& model, const physics::VecX& x,
                                   physics::LyingSide lying_on, double body_length);

}  // namespace lockworm::analysis
