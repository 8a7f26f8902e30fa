// Behaviour scoring against synthetic worms whose reversals, turns and
// headings are inputs of the test: rigid straight midlines moved along and
// turned about their axis, a curled midline whose head touches its tail
// (omega) and one whose head loop crosses the body (delta).
#include "analysis/behaviour.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace lockworm::analysis {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kL = 1e-3;  // body length, m
constexpr int kPoints = 49;

// A straight worm of length kL, its head at `head`, pointing along `angle`.
MidlineFrame straight(double t, const Eigen::Vector2d& head, double angle) {
  MidlineFrame f;
  f.time = t;
  const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
  for (int i = 0; i < kPoints; ++i) f.points.push_back(head - dir * (kL * i / (kPoints - 1)));
  return f;
}

// Forward at 0.1 mm/s for 2 s, back for 1 s, forward for 2 s, along +x;
// the head sways sideways by 10 um at 1 Hz, as a crawl's head sweep moves
// the axis without moving the worm back.
std::vector<MidlineFrame> forward_back_forward() {
  std::vector<MidlineFrame> frames;
  for (int k = 0; k <= 500; ++k) {
    const double t = 0.01 * k;
    const double x = t <= 2.0 ? 1e-4 * t : t <= 3.0 ? 2e-4 - 1e-4 * (t - 2.0) : 1e-4 + 1e-4 * (t - 3.0);
    MidlineFrame f = straight(t, {x, 0.0}, 0.0);
    f.points.front().y() += 10e-6 * std::sin(2.0 * kPi * t);
    frames.push_back(f);
  }
  return frames;
}

TEST(Behaviour, AReversalStartsAtTheForwardMaximumAndEndsAtTheNextMinimum) {
  const std::vector<MidlineFrame> frames = forward_back_forward();
  const Behaviour b = score_behaviour(frames);
  ASSERT_EQ(b.reversals.size(), 1U);
  const Reversal& r = b.reversals.front();
  EXPECT_NEAR(r.start_s, 2.0, 0.011);
  EXPECT_NEAR(r.end_s, 3.0, 0.011);
  EXPECT_NEAR(r.distance_m, 1e-4, 2e-6);
  EXPECT_TRUE(r.ended);
  EXPECT_TRUE(b.turns.empty());
}

TEST(Behaviour, ForwardCrawlingAloneHasNoReversal) {
  std::vector<MidlineFrame> frames;
  for (int k = 0; k <= 300; ++k) frames.push_back(straight(0.01 * k, {1e-4 * 0.01 * k, 0.0}, 0.0));
  EXPECT_TRUE(score_behaviour(frames).reversals.empty());
}

TEST(Behaviour, AReversalStillUnderWayEndsAtTheLastFrame) {
  std::vector<MidlineFrame> frames = forward_back_forward();
  frames.resize(251);  // up to 2.5 s
  const Behaviour b = score_behaviour(frames);
  ASSERT_EQ(b.reversals.size(), 1U);
  EXPECT_FALSE(b.reversals.front().ended);
  EXPECT_DOUBLE_EQ(b.reversals.front().end_s, frames.back().time);
  EXPECT_NEAR(b.reversals.front().distance_m, 0.5e-4, 2e-6);
}

TEST(Behaviour, HeadingIsUnwrappedAndSampledEveryPeriod) {
  // One and a quarter turns counterclockwise in 5 s about the midpoint.
  std::vector<MidlineFrame> frames;
  for (int k = 0; k <= 500; ++k) {
    const double t = 0.01 * k, a = 0.3 + 2.5 * kPi * t / 5.0;
    frames.push_back(straight(t, 0.5 * kL * Eigen::Vector2d(std::cos(a), std::sin(a)), a));
  }
  const Behaviour b = score_behaviour(frames);
  ASSERT_EQ(b.heading.size(), 11U);  // 0, 0.5, ..., 5 s
  for (std::size_t i = 0; i < b.heading.size(); ++i) {
    EXPECT_NEAR(b.heading[i].time_s, 0.5 * static_cast<double>(i), 1e-9);
    EXPECT_NEAR(b.heading[i].heading_deg, (0.3 + 2.5 * kPi * b.heading[i].time_s / 5.0) * 180.0 / kPi, 1e-6);
  }
  EXPECT_NEAR(b.heading.back().heading_deg - b.heading.front().heading_deg, 450.0, 1e-6);
  EXPECT_NEAR(body_heading(straight(0.0, {0.0, 0.0}, -2.0)), -2.0, 1e-12);
}

// A midline of length kL along a curve given at parameter u in [0, 1],
// resampled to kPoints equally spaced in u (close enough to arc length for
// these smooth curves).
template <typename Curve>
MidlineFrame curve(double t, Curve c) {
  MidlineFrame f;
  f.time = t;
  for (int i = 0; i < kPoints; ++i) f.points.push_back(c(static_cast<double>(i) / (kPoints - 1)));
  return f;
}

// Straight along +x for 2 s, a curl during [2, 2.5] s, then straight along
// +y for 2 s: a 90 degree turn to the left.
std::vector<MidlineFrame> turn_with(const MidlineFrame& curled) {
  std::vector<MidlineFrame> frames;
  for (int k = 0; k <= 450; ++k) {
    const double t = 0.01 * k;
    MidlineFrame f = t < 2.0 ? straight(t, {0.0, 0.0}, 0.0) : t <= 2.5 ? curled : straight(t, {0.0, 0.0}, kPi / 2);
    f.time = t;
    frames.push_back(f);
  }
  return frames;
}

TEST(Behaviour, AHeadThatTouchesTheBodyIsAnOmegaTurnWithItsChangeOfHeading) {
  // 95 % of a circle: the head ends 5 % of the body length from the tail.
  const double r = kL / (2.0 * kPi);
  const MidlineFrame curl = curve(0.0, [&](double u) {
    const double a = 2.0 * kPi * 0.95 * u;
    return Eigen::Vector2d(r * std::sin(a), r * (1.0 - std::cos(a)));
  });
  const Behaviour b = score_behaviour(turn_with(curl));
  ASSERT_EQ(b.turns.size(), 1U);
  EXPECT_EQ(b.turns.front().kind, TurnKind::omega);
  EXPECT_NEAR(b.turns.front().start_s, 2.0, 1e-9);
  EXPECT_NEAR(b.turns.front().end_s, 2.5, 1e-9);
  EXPECT_NEAR(b.turns.front().angle_deg, 90.0, 1e-6);
}

TEST(Behaviour, AHeadLoopThatCrossesTheBodyIsADeltaTurn) {
  // The alpha curve (s^2 - 1, s (s^2 - 1)), s from -1.5 to 1.5, crosses
  // itself at s = -1 (the head's third) and s = +1 (sampled off the
  // crossing point itself).
  const MidlineFrame alpha = curve(0.0, [&](double u) {
    const double s = -1.49 + 3.0 * u;
    return Eigen::Vector2d(0.2 * kL * (s * s - 1.0), 0.2 * kL * s * (s * s - 1.0));
  });
  const Behaviour b = score_behaviour(turn_with(alpha));
  ASSERT_EQ(b.turns.size(), 1U);
  EXPECT_EQ(b.turns.front().kind, TurnKind::delta);
  EXPECT_NEAR(b.turns.front().angle_deg, 90.0, 1e-6);
}

TEST(Behaviour, ACurvedBodyWhoseHeadStaysClearIsNoTurn) {
  const double r = kL / (2.0 * kPi);
  const MidlineFrame half = curve(0.0, [&](double u) {
    const double a = kPi * u;  // a half circle: head and tail a diameter apart
    return Eigen::Vector2d(2.0 * r * std::sin(a), 2.0 * r * (1.0 - std::cos(a)));
  });
  EXPECT_TRUE(score_behaviour(turn_with(half)).turns.empty());
}

TEST(Behaviour, OptionsOutOfRangeAreRefused) {
  const std::vector<MidlineFrame> frames = forward_back_forward();
  BehaviourOptions o;
  o.reversal_threshold_m = 0.0;
  EXPECT_THROW(score_behaviour(frames, o), std::invalid_argument);
  o = {};
  o.contact_skip_fraction = 1.0;
  EXPECT_THROW(score_behaviour(frames, o), std::invalid_argument);
  o = {};
  o.heading_every_s = -1.0;
  EXPECT_THROW(score_behaviour(frames, o), std::invalid_argument);
}

}  // namespace
}  // namespace lockworm::analysis
