// trajectory.wcon: a file WCON readers accept (declared units, one track with
// t, x, y), midlines of 49 points equally spaced along the arc, head first.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>

#include "run/wcon.hpp"

namespace lockworm::run {

using namespace lockworm::analysis;

namespace {

TEST(Wcon, ResamplingIsUniformInArcLength) {
  // An L of legs 3 and 1 (arc length 4): 5 points land every 1.
  const std::vector<Eigen::Vector2d> l{{0, 0}, {3, 0}, {3, 1}};
  const auto r = resample_midline(l, 5);
  ASSERT_EQ(r.size(), 5u);
  const std::vector<Eigen::Vector2d> want{{0, 0}, {1, 0}, {2, 0}, {3, 0}, {3, 1}};
  for (std::size_t i = 0; i < r.size(); ++i) EXPECT_NEAR((r[i] - want[i]).norm(), 0.0, 1e-12) << i;
  EXPECT_THROW(resample_midline({{0, 0}}, 5), std::invalid_argument);
}

TEST(Wcon, FileHasUnitsOneTrackAndFullMidlines) {
  std::vector<analysis::MidlineFrame> frames;
  for (int k = 0; k < 3; ++k) {
    analysis::MidlineFrame f;
    f.time = 0.01 * k;
    // A quarter circle of radius 1 mm, shifted by k um in x.
    for (int i = 0; i < 25; ++i) {
      const double a = 0.5 * std::numbers::pi * i / 24;
      f.points.emplace_back(1e-3 * std::cos(a) + 1e-6 * k, 1e-3 * std::sin(a));
    }
    frames.push_back(f);
  }
  const auto file = std::filesystem::path(::testing::TempDir()) / "t.wcon";
  write_wcon(file, frames, "scene.json");
  const auto doc = nlohmann::json::parse(std::ifstream(file));
  EXPECT_EQ(doc["units"]["t"], "s");
  EXPECT_EQ(doc["units"]["x"], "mm");
  ASSERT_EQ(doc["data"].size(), 1u);
  const auto& track = doc["data"][0];
  ASSERT_EQ(track["t"].size(), 3u);
  EXPECT_DOUBLE_EQ(track["t"][2].get<double>(), 0.02);
  ASSERT_EQ(track["x"][1].size(), 49u);
  EXPECT_NEAR(track["x"][1][0].get<double>(), 1.001, 1e-9) << "head first, in mm";
  EXPECT_NEAR(track["y"][1][48].get<double>(), 1.0, 1e-9);
  // Equal spacing along the (polygonal) arc, within the 0.1 um rounding.
  double first = std::hypot(track["x"][0][1].get<double>() - track["x"][0][0].get<double>(),
                            track["y"][0][1].get<double>() - track["y"][0][0].get<double>());
  for (int i = 1; i < 48; ++i) {
    const double d = std::hypot(track["x"][0][i + 1].get<double>() - track["x"][0][i].get<double>(),
                                track["y"][0][i + 1].get<double>() - track["y"][0][i].get<double>());
    EXPECT_NEAR(d, first, 2e-4) << i;
  }
}

}  // namespace
}  // namespace lockworm::run
