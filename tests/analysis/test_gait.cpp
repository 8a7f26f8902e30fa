// Gait metrics against synthetic worms whose answers are known analytically:
// midlines are built from a prescribed curvature field, so frequency,
// wavelength, direction and displacement are inputs, not outputs, of the test.
#include "analysis/gait.hpp"
#include "analysis/record.hpp"

#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <ostream>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace lockworm::physics {

using namespace lockworm::analysis;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kL = 1e-3;  // body length, m

Eigen::Vector2d rotate(const Eigen::Vector2d& v, double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

// kappa(s, t) = A sin(2 pi (s / lambda - direction * f t))
//              + C sin(2 pi (s / lambda + direction * f t)) + drift0 + drift1 t,
// s from the head. direction +1 puts the crests of the A wave at
// s = lambda f t, i.e. moving toward the tail; C is a counter-travelling wave.
struct Worm {
  int points = 49;
  double amplitude = 6.0 / kL;  // 1/m; a typical crawling amplitude
  double counter_amplitude = 0.0;
  double wavelength = 0.65 * kL;
  double frequency = 0.5;
  int direction = +1;
  double drift0 = 0.0;  // 1/m
  double drift1 = 0.0;  // 1/(m s)
  double speed = 0.0;   // rigid translation along the heading, m/s
  Eigen::Vector2d heading{1.0, 0.0};
  double duration = 10.0;
  double dt = 0.05;
  double jitter = 0.0;  // fraction of dt by which frame times wander
};

std::vector<double> frame_times(const Worm& w) {
  const int n = static_cast<int>(std::lround(w.duration / w.dt)) + 1;
  std::vector<double> t(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    // Deterministic, irregular wander; the ends stay put so the record length
    // is exact.
    const double wander = (j == 0 || j == n - 1) ? 0.0 : w.jitter * w.dt * std::sin(12.9898 * j);
    t[static_cast<std::size_t>(j)] = j * w.dt + wander;
  }
  return t;
}

// Integrates the curvature field twice. Each interior point's turning angle is
// the exact integral of kappa over its half-segments, so the discrete
// curvature is a pure tone in time at every point.
std::vector<Eigen::Vector2d> worm_shape(const Worm& w, double t) {
  const int n = w.points;
  const double h = kL / (n - 1);
  const double k = 2.0 * kPi / w.wavelength;
  const double phase = -w.direction * 2.0 * kPi * w.frequency * t;
  std::vector<double> angle(static_cast<std::size_t>(n - 1), 0.0);  // per segment
  for (int i = 1; i + 1 < n; ++i) {
    const double a = i * h - 0.5 * h;
    const double b = i * h + 0.5 * h;
    const double turn = w.amplitude / k * (std::cos(k * a + phase) - std::cos(k * b + phase)) +
                        w.counter_amplitude / k * (std::cos(k * a - phase) - std::cos(k * b - phase)) +
                        (w.drift0 + w.drift1 * t) * h;
    angle[static_cast<std::size_t>(i)] = angle[static_cast<std::size_t>(i - 1)] + turn;
  }
  // Keep the body's mean direction on the heading, as a crawling worm's is.
  double mean = 0.0;
  for (double a : angle) mean += a;
  mean /= static_cast<double>(angle.size());
  const Eigen::Vector2d back = -w.heading.normalized();
  std::vector<Eigen::Vector2d> pts(static_cast<std::size_t>(n));
  pts[0] = w.speed * t * w.heading.normalized();
  for (int i = 0; i + 1 < n; ++i) {
    pts[static_cast<std::size_t>(i + 1)] =
        pts[static_cast<std::size_t>(i)] + h * rotate(back, angle[static_cast<std::size_t>(i)] - mean);
  }
  return pts;
}

std::vector<MidlineFrame> make_frames(const Worm& w) {
  std::vector<MidlineFrame> frames;
  for (double t : frame_times(w)) frames.push_back({t, worm_shape(w, t)});
  return frames;
}

// Mean of segment midpoints: for the equal segments built here this is the
// centre of mass of the midline as a uniform wire.
Eigen::Vector2d segment_midpoint_mean(const std::vector<Eigen::Vector2d>& pts) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) sum += 0.5 * (pts[i] + pts[i + 1]);
  return sum / static_cast<double>(pts.size() - 1);
}

// Uniform jitter in [-amplitude, amplitude] on every coordinate, standing in
// for tracking noise. The raw engine output is used because, unlike the
// standard distributions, it is the same on every standard library.
void add_jitter(std::vector<MidlineFrame>& frames, double amplitude) {
  std::mt19937_64 rng(20240607u);
  auto uniform = [&] { return amplitude * (2.0 * static_cast<double>(rng() >> 11) * 0x1.0p-53 - 1.0); };
  for (MidlineFrame& f : frames) {
    for (Eigen::Vector2d& p : f.points) {
      p.x() += uniform();
      p.y() += uniform();
    }
  }
}

// ---------------------------------------------------------------- curvature

std::vector<Eigen::Vector2d> arc(double radius, const std::vector<double>& angles) {
  std::vector<Eigen::Vector2d> pts;
  const Eigen::Vector2d centre(0.3e-3, -0.2e-3);
  for (double a : angles) pts.push_back(centre + radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
  return pts;
}

TEST(MidlineCurvature, CounterclockwiseArcIsPositiveInverseRadius) {
  const double r = 0.2e-3;
  std::vector<double> angles;
  for (int i = 0; i < 49; ++i) angles.push_back(0.4 + 3.0 * i / 48.0);
  const std::vector<double> kappa = midline_curvature(arc(r, angles));
  ASSERT_EQ(kappa.size(), 47u);
  for (double k : kappa) EXPECT_NEAR(k, 1.0 / r, 0.005 / r);
}

TEST(MidlineCurvature, ClockwiseArcIsNegativeInverseRadius) {
  const double r = 0.5e-3;
  std::vector<double> angles;
  for (int i = 0; i < 25; ++i) angles.push_back(2.0 - 2.0 * i / 24.0);
  for (double k : midline_curvature(arc(r, angles))) EXPECT_NEAR(k, -1.0 / r, 0.005 / r);
}

TEST(MidlineCurvature, UnevenlySpacedArc) {
  // Segment angles vary by a factor of about three.
  const double r = 0.3e-3;
  std::vector<double> angles;
  double a = 0.0;
  for (int i = 0; i < 40; ++i) {
    angles.push_back(a);
    a += 0.05 * (1.0 + 0.5 * std::sin(1.7 * i));
  }
  for (double k : midline_curvature(arc(r, angles))) EXPECT_NEAR(k, 1.0 / r, 0.005 / r);
}

TEST(MidlineCurvature, RightAngleTurn) {
  // Turning +pi/2 over a mean segment length of 1.
  const std::vector<double> left = midline_curvature({{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}});
  ASSERT_EQ(left.size(), 1u);
  EXPECT_NEAR(left[0], kPi / 2.0, 1e-12);
  const std::vector<double> right = midline_curvature({{0.0, 0.0}, {1.0, 0.0}, {1.0, -1.0}});
  EXPECT_NEAR(right[0], -kPi / 2.0, 1e-12);
}

TEST(MidlineCurvature, StraightLineIsZero) {
  std::vector<Eigen::Vector2d> pts;
  const Eigen::Vector2d dir = Eigen::Vector2d(3.0, -7.0).normalized();
  for (int i = 0; i < 49; ++i) pts.push_back(Eigen::Vector2d(1e-4, 2e-4) + (kL * i / 48.0) * dir);
  for (double k : midline_curvature(pts)) EXPECT_NEAR(k, 0.0, 1e-6 / kL);
}

TEST(MidlineCurvature, TooFewPointsHaveNoInterior) {
  EXPECT_TRUE(midline_curvature({}).empty());
  EXPECT_TRUE(midline_curvature({{0.0, 0.0}, {1.0, 0.0}}).empty());
}

// ------------------------------------------------------------- travelling wave

struct WaveCase {
  int points;
  double wavelength_bl;
  double frequency;
  int direction;
};

std::ostream& operator<<(std::ostream& os, const WaveCase& c) {
  return os << "N=" << c.points << " lambda/L=" << c.wavelength_bl << " f=" << c.frequency << " dir=" << c.direction;
}

class TravellingWave : public ::testing::TestWithParam<WaveCase> {};

TEST_P(TravellingWave, RecoversFrequencyWavelengthAndDirection) {
  const WaveCase c = GetParam();
  Worm w;
  w.points = c.points;
  w.wavelength = c.wavelength_bl * kL;
  w.frequency = c.frequency;
  w.direction = c.direction;
  w.speed = 0.2e-3;
  const GaitMetrics m = measure_gait(make_frames(w), w.heading);
  EXPECT_NEAR(m.frequency_hz, c.frequency, 0.02 * c.frequency);
  EXPECT_NEAR(m.wavelength_body_lengths, c.wavelength_bl, 0.03 * c.wavelength_bl);
  EXPECT_EQ(m.wave_direction, static_cast<double>(c.direction));
}

INSTANTIATE_TEST_SUITE_P(Grid, TravellingWave,
                         ::testing::Values(WaveCase{49, 0.65, 0.5, +1}, WaveCase{49, 0.65, 1.7, +1},
                                           WaveCase{49, 1.5, 0.5, +1}, WaveCase{49, 1.5, 1.7, +1},
                                           WaveCase{25, 0.65, 0.5, +1}, WaveCase{25, 0.65, 1.7, +1},
                                           WaveCase{25, 1.5, 0.5, +1}, WaveCase{25, 1.5, 1.7, +1},
                                           WaveCase{49, 0.65, 0.5, -1}, WaveCase{49, 0.65, 1.7, -1},
                                           WaveCase{49, 1.5, 0.5, -1}, WaveCase{49, 1.5, 1.7, -1},
                                           WaveCase{25, 0.65, 0.5, -1}, WaveCase{25, 1.5, 1.7, -1},
                                           WaveCase{13, 0.65, 0.5, +1}, WaveCase{13, 1.5, 1.7, -1}));

TEST(Gait, CurvatureDriftDoesNotBiasTheWave) {
  // A steady turn plus a slowly tightening one, as when a worm steers.
  Worm w;
  w.frequency = 1.7;
  w.drift0 = 2.0 / kL;
  w.drift1 = 0.3 / kL;
  GaitMetrics m = measure_gait(make_frames(w), w.heading);
  EXPECT_NEAR(m.frequency_hz, 1.7, 0.02 * 1.7);
  EXPECT_NEAR(m.wavelength_body_lengths, 0.65, 0.03 * 0.65);
  EXPECT_EQ(m.wave_direction, 1.0);

  // A faint undulation under the same drift: the drift holds most of the
  // curvature variance, and must not count against the undulation.
  w.amplitude = 0.5 / kL;
  m = measure_gait(make_frames(w), w.heading);
  EXPECT_NEAR(m.frequency_hz, 1.7, 0.02 * 1.7);
  EXPECT_NEAR(m.wavelength_body_lengths, 0.65, 0.03 * 0.65);
  EXPECT_EQ(m.wave_direction, 1.0);
}

TEST(Gait, PureToneIsMeasuredExactly) {
  // A frequency between the search grid's points and a record that is not a
  // whole number of periods: the least-squares refinement has no excuse for
  // more than rounding-level error on a pure tone.
  Worm w;
  w.points = 25;
  w.frequency = 0.937;
  w.wavelength = 0.83 * kL;
  w.duration = 7.3;
  w.dt = 0.033;
  const GaitMetrics m = measure_gait(make_frames(w), w.heading);
  EXPECT_NEAR(m.frequency_hz, 0.937, 1e-6 * 0.937);
  EXPECT_NEAR(m.wavelength_body_lengths, 0.83, 1e-6 * 0.83);
}

TEST(Gait, IrregularFrameTimes) {
  Worm w;
  w.frequency = 1.7;
  w.jitter = 0.3;
  const GaitMetrics m = measure_gait(make_frames(w), w.heading);
  EXPECT_NEAR(m.frequency_hz, 1.7, 0.02 * 1.7);
  EXPECT_NEAR(m.wavelength_body_lengths, 0.65, 0.03 * 0.65);
  EXPECT_EQ(m.wave_direction, 1.0);
}

TEST(Gait, WaveShorterThanTheMidBodyBand) {
  // The 30-70 % band holds a whole wavelength, so the band-mean curvature
  // cancels; the frequency must still be found.
  Worm w;
  w.wavelength = 0.4 * kL;
  w.frequency = 0.5;
  const GaitMetrics m = measure_gait(make_frames(w), w.heading);
  EXPECT_NEAR(m.frequency_hz, 0.5, 0.02 * 0.5);
  EXPECT_NEAR(m.wavelength_body_lengths, 0.4, 0.03 * 0.4);
}

TEST(Gait, DenselySampledMidline) {
  Worm w;
  w.points = 201;
  w.frequency = 0.8;
  w.wavelength = 0.8 * kL;
  w.duration = 6.0;
  w.dt = 0.03;
  const GaitMetrics m = measure_gait(make_frames(w), w.heading);
  EXPECT_NEAR(m.frequency_hz, 0.8, 0.02 * 0.8);
  EXPECT_NEAR(m.wavelength_body_lengths, 0.8, 0.03 * 0.8);
  EXPECT_EQ(m.wave_direction, 1.0);
}

// ----------------------------------------------------------------- still body

TEST(Gait, StraightWormHasNoUndulation) {
  Worm w;
  w.amplitude = 0.0;
  w.speed = 0.2e-3;
  const GaitMetrics m = measure_gait(make_frames(w), w.heading);
  EXPECT_EQ(m.frequency_hz, 0.0);
  EXPECT_EQ(m.wavelength_body_lengths, 0.0);
  EXPECT_EQ(m.wave_direction, 0.0);
  EXPECT_NEAR(m.distance_m, 0.2e-3 * 10.0, 1e-9 * 0.2e-3 * 10.0);
}

TEST(Gait, AmplitudeThreshold) {
  // Either side of the documented 1e-3 / body length threshold.
  Worm w;
  w.amplitude = 1e-4 / kL;
  GaitMetrics m = measure_gait(make_frames(w), w.heading);
  EXPECT_EQ(m.frequency_hz, 0.0);
  EXPECT_EQ(m.wavelength_body_lengths, 0.0);
  w.amplitude = 1e-2 / kL;
  m = measure_gait(make_frames(w), w.heading);
  EXPECT_NEAR(m.frequency_hz, 0.5, 0.02 * 0.5);
  EXPECT_NEAR(m.wavelength_body_lengths, 0.65, 0.03 * 0.65);
}

TEST(Gait, TooFewPeriods) {
  // One period in the record is below the 1.5 needed; two are enough.
  Worm w;
  w.frequency = 0.1;
  GaitMetrics m = measure_gait(make_frames(w), w.heading);
  EXPECT_EQ(m.frequency_hz, 0.0);
  EXPECT_EQ(m.wavelength_body_lengths, 0.0);
  EXPECT_EQ(m.wave_direction, 0.0);
  w.frequency = 0.2;
  m = measure_gait(make_frames(w), w.heading);
  EXPECT_NEAR(m.frequency_hz, 0.2, 0.02 * 0.2);
}

TEST(Gait, TrackingNoiseAloneIsNoUndulation) {
  // The jitter's curvature is a hundred times the amplitude threshold, so only
  // the significance test can reject it.
  Worm w;
  w.amplitude = 0.0;
  w.speed = 0.2e-3;
  std::vector<MidlineFrame> frames = make_frames(w);
  add_jitter(frames, 1.5e-6);
  const GaitMetrics m = measure_gait(frames, w.heading);
  EXPECT_EQ(m.frequency_hz, 0.0);
  EXPECT_EQ(m.wavelength_body_lengths, 0.0);
  EXPECT_EQ(m.wave_direction, 0.0);
}

TEST(Gait, UndulationSurvivesTrackingNoise) {
  Worm w;
  w.points = 25;
  w.frequency = 1.7;
  std::vector<MidlineFrame> frames = make_frames(w);
  add_jitter(frames, 1.5e-6);
  const GaitMetrics m = measure_gait(frames, w.heading);
  EXPECT_NEAR(m.frequency_hz, 1.7, 0.02 * 1.7);
  EXPECT_NEAR(m.wavelength_body_lengths, 0.65, 0.03 * 0.65);
  EXPECT_EQ(m.wave_direction, 1.0);
}

TEST(Gait, StandingWaveWithMidBodyNodeHasFrequencyButNoDirection) {
  // Equal and opposite waves of one body length: nodes at the head, the
  // middle and the tail. The curvature at the middle point, and its mean over
  // the symmetric mid-body band, are zero at all times.
  Worm w;
  w.wavelength = kL;
  w.frequency = 1.7;
  w.amplitude = 3.0 / kL;
  w.counter_amplitude = 3.0 / kL;
  const GaitMetrics m = measure_gait(make_frames(w), w.heading);
  EXPECT_NEAR(m.frequency_hz, 1.7, 0.02 * 1.7);
  EXPECT_EQ(m.wavelength_body_lengths, 0.0);
  EXPECT_EQ(m.wave_direction, 0.0);
}

TEST(Gait, MixedWavesReportTheDominantDirection) {
  // (|F|^2 - |B|^2) / (|F|^2 + |B|^2) = +-0.83: one direction clearly wins.
  Worm w;
  w.wavelength = kL;
  w.amplitude = 5.0 / kL;
  w.counter_amplitude = 1.5 / kL;
  GaitMetrics m = measure_gait(make_frames(w), w.heading);
  EXPECT_NEAR(m.frequency_hz, 0.5, 0.02 * 0.5);
  EXPECT_EQ(m.wave_direction, 1.0);
  std::swap(w.amplitude, w.counter_amplitude);
  m = measure_gait(make_frames(w), w.heading);
  EXPECT_NEAR(m.frequency_hz, 0.5, 0.02 * 0.5);
  EXPECT_EQ(m.wave_direction, -1.0);
}

TEST(Gait, StandingFlexionHasNoWave) {
  // The whole body bends in phase (infinite wavelength): there is a frequency
  // but no travelling wave.
  Worm w;
  w.amplitude = 0.0;
  w.frequency = 0.0;
  std::vector<MidlineFrame> frames;
  for (double t : frame_times(w)) {
    w.drift0 = 3.0 / kL * std::sin(2.0 * kPi * 0.7 * t);
    frames.push_back({t, worm_shape(w, t)});
  }
  const GaitMetrics m = measure_gait(frames, w.heading);
  EXPECT_NEAR(m.frequency_hz, 0.7, 0.02 * 0.7);
  EXPECT_EQ(m.wavelength_body_lengths, 0.0);
  EXPECT_EQ(m.wave_direction, 0.0);
}

// --------------------------------------------------------------- displacement

TEST(Gait, RigidTranslationForwardAndBackward) {
  // A frozen bent posture carried along an oblique heading.
  for (double speed : {0.2e-3, -0.2e-3}) {
    Worm w;
    w.frequency = 0.0;
    w.speed = speed;
    w.heading = Eigen::Vector2d(std::cos(0.6), std::sin(0.6));
    const GaitMetrics m = measure_gait(make_frames(w), w.heading);
    const double expected = speed * w.duration;
    EXPECT_NEAR(m.distance_m, expected, 1e-9 * std::abs(expected));
    EXPECT_NEAR(m.speed_m_per_s, speed, 1e-9 * std::abs(speed));
    EXPECT_EQ(m.frequency_hz, 0.0);
  }
}

TEST(Gait, SidewaysTranslationIsNoDistance) {
  Worm w;
  w.frequency = 0.0;
  w.speed = 0.2e-3;
  w.heading = Eigen::Vector2d(0.0, 1.0);
  const std::vector<MidlineFrame> frames = make_frames(w);
  const GaitMetrics m = measure_gait(frames, Eigen::Vector2d(1.0, 0.0));
  EXPECT_NEAR(m.distance_m, 0.0, 1e-9 * 0.2e-3 * w.duration);
}

TEST(Gait, HeadingNeedNotBeUnitLength) {
  Worm w;
  w.frequency = 0.0;
  w.speed = 0.2e-3;
  const std::vector<MidlineFrame> frames = make_frames(w);
  const GaitMetrics unit = measure_gait(frames, w.heading);
  const GaitMetrics scaled = measure_gait(frames, 7.5 * w.heading);
  EXPECT_NEAR(scaled.distance_m, unit.distance_m, 1e-12 * std::abs(unit.distance_m));
}

TEST(Gait, RodSpinningAboutItsMiddleOnlyTranslates) {
  // The shape changes (orientation) but the centre of mass moves only with
  // the imposed translation, whatever the centroid convention.
  const double speed = -0.15e-3;
  const Eigen::Vector2d heading = Eigen::Vector2d(1.0, 2.0).normalized();
  std::vector<MidlineFrame> frames;
  for (int j = 0; j <= 100; ++j) {
    const double t = 0.03 * j;
    const Eigen::Vector2d centre = Eigen::Vector2d(0.1e-3, 0.4e-3) + speed * t * heading;
    const Eigen::Vector2d axis = rotate(heading, 0.9 * t);
    MidlineFrame f{t, {}};
    for (int i = 0; i < 25; ++i) f.points.push_back(centre + kL * (0.5 - i / 24.0) * axis);
    frames.push_back(f);
  }
  const GaitMetrics m = measure_gait(frames, heading);
  const double expected = speed * 3.0;
  EXPECT_NEAR(m.distance_m, expected, 1e-9 * std::abs(expected));
  EXPECT_NEAR(m.speed_m_per_s, speed, 1e-9 * std::abs(speed));
}

TEST(Gait, UndulatingWormDistanceIsCentroidDisplacement) {
  Worm w;
  w.speed = 0.2e-3;
  w.frequency = 1.7;
  w.duration = 7.3;  // not a whole number of periods, so the shape term is non-zero
  w.heading = Eigen::Vector2d(-0.6, 0.8);
  const std::vector<MidlineFrame> frames = make_frames(w);
  const GaitMetrics m = measure_gait(frames, w.heading);
  const double expected =
      (segment_midpoint_mean(frames.back().points) - segment_midpoint_mean(frames.front().points)).dot(w.heading);
  EXPECT_NEAR(m.distance_m, expected, 1e-9 * w.speed * w.duration);
  EXPECT_NEAR(m.speed_m_per_s, expected / w.duration, 1e-9 * w.speed);

  // The translation adds exactly speed * duration to the shape's own drift.
  Worm still = w;
  still.speed = 0.0;
  const GaitMetrics shape_only = measure_gait(make_frames(still), still.heading);
  EXPECT_NEAR(m.distance_m - shape_only.distance_m, w.speed * w.duration, 1e-9 * w.speed * w.duration);
}

// ----------------------------------------------------------------- bad input

TEST(Gait, RejectsBadInput) {
  Worm w;
  w.duration = 1.0;
  const std::vector<MidlineFrame> good = make_frames(w);
  const Eigen::Vector2d heading(1.0, 0.0);
  ASSERT_NO_THROW(measure_gait(good, heading));

  EXPECT_THROW(measure_gait({}, heading), std::invalid_argument);
  EXPECT_THROW(measure_gait({good.front()}, heading), std::invalid_argument);

  std::vector<MidlineFrame> bad = good;
  bad[3].points.pop_back();
  EXPECT_THROW(measure_gait(bad, heading), std::invalid_argument);

  bad = good;
  for (MidlineFrame& f : bad) f.points.resize(2);
  EXPECT_THROW(measure_gait(bad, heading), std::invalid_argument);

  bad = good;
  bad[5].time = bad[4].time;
  EXPECT_THROW(measure_gait(bad, heading), std::invalid_argument);
  bad = good;
  bad[5].time = bad[4].time - 0.01;
  EXPECT_THROW(measure_gait(bad, heading), std::invalid_argument);

  EXPECT_THROW(measure_gait(good, Eigen::Vector2d::Zero()), std::invalid_argument);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(measure_gait(good, Eigen::Vector2d(nan, 1.0)), std::invalid_argument);

  bad = good;
  bad[2].points[7].y() = nan;
  EXPECT_THROW(measure_gait(bad, heading), std::invalid_argument);

  bad = good;
  for (Eigen::Vector2d& p : bad[6].points) p = Eigen::Vector2d(1e-4, 1e-4);
  EXPECT_THROW(measure_gait(bad, heading), std::invalid_argument);
}

}  // namespace
}  // namespace lockworm::physics

// ------------------------------------------------- a long record, in windows

namespace lockworm::physics {
namespace {

using namespace lockworm::analysis;

TEST(GaitInWindows, ARecordOfOneWindowIsMeasuredAsAWhole) {
  Worm w;
  w.frequency = 1.7;
  w.speed = 0.2e-3;
  w.duration = kGaitWindowSeconds;
  const std::vector<MidlineFrame> frames = make_frames(w);
  const GaitMetrics whole = measure_gait(frames, w.heading);
  const GaitMetrics windows = measure_gait_in_windows(frames, w.heading);
  EXPECT_EQ(windows.frequency_hz, whole.frequency_hz);
  EXPECT_EQ(windows.wavelength_body_lengths, whole.wavelength_body_lengths);
  EXPECT_EQ(windows.wave_direction, whole.wave_direction);
  EXPECT_EQ(windows.distance_m, whole.distance_m);
  EXPECT_EQ(windows.speed_m_per_s, whole.speed_m_per_s);
}

TEST(GaitInWindows, ALongRecordGivesTheWholeRecordsGait) {
  // 50 s: three windows of 16.7 s, each a travelling wave of the same gait.
  Worm w;
  w.frequency = 0.43;
  w.wavelength = 0.7 * kL;
  w.speed = 0.15e-3;
  w.duration = 50.0;
  const std::vector<MidlineFrame> frames = make_frames(w);
  const GaitMetrics m = measure_gait_in_windows(frames, w.heading);
  EXPECT_NEAR(m.frequency_hz, 0.43, 1e-3 * 0.43);
  EXPECT_NEAR(m.wavelength_body_lengths, 0.7, 0.01 * 0.7);
  EXPECT_EQ(m.wave_direction, 1.0);
  const GaitMetrics whole = measure_gait(frames, w.heading);
  EXPECT_DOUBLE_EQ(m.distance_m, whole.distance_m);
  EXPECT_DOUBLE_EQ(m.speed_m_per_s, whole.speed_m_per_s);
  EXPECT_NEAR(m.speed_m_per_s, 0.15e-3, 1e-3 * 0.15e-3);
}

TEST(GaitInWindows, ADenseRecordIsThinnedToTheFrameBudget) {
  // 10 s at 1 kHz: 10001 frames in one window, measured on every third.
  Worm w;
  w.frequency = 1.7;
  w.wavelength = 1.5 * kL;
  w.dt = 0.001;
  const GaitMetrics m = measure_gait_in_windows(make_frames(w), w.heading);
  EXPECT_NEAR(m.frequency_hz, 1.7, 1e-3 * 1.7);
  EXPECT_NEAR(m.wavelength_body_lengths, 1.5, 0.01 * 1.5);
  EXPECT_EQ(m.wave_direction, 1.0);
}

TEST(GaitInWindows, RejectsBadInput) {
  Worm w;
  const std::vector<MidlineFrame> frames = make_frames(w);
  EXPECT_THROW(measure_gait_in_windows(frames, w.heading, 0.0), std::invalid_argument);
  EXPECT_THROW(measure_gait_in_windows(std::vector<MidlineFrame>{frames.front()}, w.heading), std::invalid_argument);
  EXPECT_THROW(measure_gait_in_windows(frames, Eigen::Vector2d::Zero()), std::invalid_argument);
}

}  // namespace
}  // namespace lockworm::physics

// ------------------------------------------ the report's kymograph curvature

namespace lockworm::physics {
namespace {

// The body bent onto a circle of radius R in the floor plane, concave towards
// its body-frame +y (node (x, y, z) goes to radius R - y about (0, R)), after
// turning the cross-section by `roll` about the body axis. The ring centres
// lie exactly on the circle, so the curvature is 1/R.
VecX bent_body(const Model& model, double radius, double roll) {
  VecX x = model.geometry().rest_positions;
  for (Eigen::Index i = 0; i < x.size(); i += 3) {
    const double y = std::cos(roll) * x[i + 1] - std::sin(roll) * x[i + 2];
    const double z = std::sin(roll) * x[i + 1] + std::cos(roll) * x[i + 2];
    const double phi = x[i] / radius;
    x[i] = (radius - y) * std::sin(phi);
    x[i + 1] = radius - (radius - y) * std::cos(phi);
    x[i + 2] = z;
  }
  return x;
}

TEST(SideCurvature, IsTheArcsCurvatureTowardsTheFacingSide) {
  ModelParams params;
  params.body.rings = 25;
  const Model model = Model::worm(params);
  const double length = params.body.length;
  const double radius = 2.0 * length;
  // On its belly (body frame as built: left is +y): bent towards its left.
  std::vector<double> row = side_curvature(model, bent_body(model, radius, 0.0), LyingSide::ventral, length);
  ASSERT_EQ(row.size(), 25u);
  for (const double k : row) EXPECT_NEAR(k, length / radius, 1e-3 * length / radius);
  // Rolled onto its left side, dorsal (+z) turned to +y: bent towards dorsal.
  row = side_curvature(model, bent_body(model, radius, -kPi / 2), LyingSide::left, length);
  for (const double k : row) EXPECT_NEAR(k, length / radius, 1e-3 * length / radius);
  // Rolled the other way, dorsal faces -y: the same bend is towards ventral.
  row = side_curvature(model, bent_body(model, radius, kPi / 2), LyingSide::right, length);
  for (const double k : row) EXPECT_NEAR(k, -length / radius, 1e-3 * length / radius);
}

}  // namespace
}  // namespace lockworm::physics
