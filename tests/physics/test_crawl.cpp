// Whole crawling runs (system tests): the sine driver (seed eq. 7) on the
// floor moves the worm forward, and the reversed wave moves it backward.
#include <gtest/gtest.h>

#include "analysis/gait.hpp"
#include "physics/integrator.hpp"
#include "physics/sine_driver.hpp"

namespace lp = lockworm::physics;

namespace {

lockworm::analysis::GaitMetrics crawl(const lp::ModelParams& p, lp::SineDriverParams drive, lp::LyingSide side, double seconds) {
  const lp::Model m = lp::Model::worm(p);
  lp::Stepper stepper(m);
  lp::State s = m.initial_state({0.0, 0.0, 0.0, side});
  std::vector<lockworm::analysis::MidlineFrame> frames;
  auto record = [&] {
    lockworm::analysis::MidlineFrame f{s.time, {}};
    for (const auto& c : lp::ring_centres(m, s.x)) f.points.emplace_back(c.x(), c.y());
    frames.push_back(f);
  };
  record();
  const auto steps = static_cast<int>(seconds / p.dt);
  for (int k = 0; k < steps; ++k) {
    s.theta = lp::sine_theta(drive, s.time);
    stepper.step(s);
    if ((k + 1) % 20 == 0) record();
  }
  return lockworm::analysis::measure_gait(frames, {1.0, 0.0});
}

}  // namespace

TEST(Crawl, SeedWormCrawlsForwardAndReversedWaveGoesBackward) {
  lp::SineDriverParams drive;  // C = 2000, T = 2 s, left against right
  const auto fwd = crawl(lp::preset_seed2014(), drive, lp::LyingSide::ventral, 4.0);
  drive.forward = false;
  const auto back = crawl(lp::preset_seed2014(), drive, lp::LyingSide::ventral, 4.0);
  EXPECT_GT(fwd.distance_m, 0.05e-3);
  EXPECT_LT(back.distance_m, -0.05e-3);
  EXPECT_NEAR(fwd.frequency_hz, 0.5, 0.02);
  EXPECT_EQ(fwd.wave_direction, 1.0);
  EXPECT_EQ(back.wave_direction, -1.0);
}

TEST(Crawl, PhysiologicalWormOnItsSideCrawlsLikeARealWorm) {
  lp::SineDriverParams drive;
  drive.amplitude = 10.0;
  drive.plane = lp::BendPlane::dorsal_ventral;
  const auto fwd = crawl(lp::preset_physiological(), drive, lp::LyingSide::left, 4.0);
  // Real worms on agar: ~0.1-0.3 mm/s, ~0.3-0.8 Hz, wavelength ~0.5-0.8
  // body lengths (Cronin et al. 2005; Boyle, Berri & Cohen 2012).
  EXPECT_GT(fwd.speed_m_per_s, 0.1e-3);
  EXPECT_LT(fwd.speed_m_per_s, 0.3e-3);
  EXPECT_NEAR(fwd.frequency_hz, 0.5, 0.02);
  EXPECT_GT(fwd.wavelength_body_lengths, 0.5);
  EXPECT_LT(fwd.wavelength_body_lengths, 0.8);
  drive.forward = false;
  const auto back = crawl(lp::preset_physiological(), drive, lp::LyingSide::right, 4.0);
  EXPECT_LT(back.speed_m_per_s, -0.1e-3);
}
