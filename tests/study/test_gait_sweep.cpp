// `lockworm bench gait`'s sweep (study/gait.hpp), cut to its two ends and
// 3 s per load: the CSV's columns, one row per load in order, and the
// trend the full sweep exists to show at its ends (frequency and
// wavelength fall from water to agar). The full sweep is `make gait`.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "study/gait.hpp"
#include "study/tradeoffs.hpp"

namespace lockworm::study {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) out.push_back(cell);
  return out;
}

fs::path scratch(const std::string& name) {
  return fs::path(::testing::TempDir()) / ("lockworm-gait-test-" + std::to_string(::getpid()) + "-" + name);
}

TEST(GaitSweep, WaterAndAgarEndsFallAndTheCsvHasItsColumns) {
  GaitOptions o;
  o.scene = fs::path(LOCKWORM_SCENES_DIR) / "crawl-neural.json";
  o.viscosities = {1e-3};
  o.duration = 3.0;  // 1.5 periods of the ~0.9 Hz crawl after its start
  o.csv = scratch("g.csv");
  o.svg = scratch("g.svg");
  const std::vector<GaitPoint> points = run_gait_sweep(o);
  ASSERT_EQ(points.size(), 2u);
  const GaitPoint &water = points[0], &agar = points[1];
  EXPECT_EQ(water.medium, "liquid");
  EXPECT_EQ(agar.medium, "agar");
  EXPECT_DOUBLE_EQ(water.load_pa_s, 1e-3);
  EXPECT_GT(agar.load_pa_s, 1.0) << "agar's resistive drag is that of a liquid of tens of Pa s";
  ASSERT_FALSE(water.diverged) << water.error;
  ASSERT_FALSE(agar.diverged) << agar.error;
  EXPECT_GT(water.frequency_hz, agar.frequency_hz);
  EXPECT_GT(water.wavelength_body_lengths, agar.wavelength_body_lengths);
  EXPECT_GT(agar.frequency_hz, 0.0);
  EXPECT_GT(agar.wavelength_body_lengths, 0.0);
  EXPECT_GT(water.speed_mm_per_s, 0.0);
  EXPECT_GT(agar.speed_mm_per_s, 0.0);

  std::ifstream csv(o.csv);
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_EQ(split(line), gait_csv_columns());
  for (const char* column : {"load_mpa_s", "frequency_hz", "wavelength_body_lengths", "speed_mm_per_s"})
    EXPECT_NE(line.find(column), std::string::npos) << column;
  std::vector<std::vector<std::string>> rows;
  while (std::getline(csv, line)) rows.push_back(split(line));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0][0], "liquid");
  EXPECT_EQ(rows[0][1], "1");  // mPa s
  EXPECT_EQ(rows[1][0], "agar");
  for (const auto& r : rows) EXPECT_EQ(r.size(), gait_csv_columns().size());

  std::ifstream svg(o.svg);
  std::stringstream text;
  text << svg.rdbuf();
  EXPECT_NE(text.str().find("<svg"), std::string::npos);
  EXPECT_NE(text.str().find("Fang-Yen"), std::string::npos) << "the published points are beside the model's";
  fs::remove(o.csv);
  fs::remove(o.svg);
}

TEST(GaitSweep, BadOptionsNameThemselves) {
  const auto error_of = [](GaitOptions o) {
    o.csv = scratch("bad.csv");
    o.svg = scratch("bad.svg");
    try {
      run_gait_sweep(o);
    } catch (const StudyError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  GaitOptions o;
  o.scene = fs::path(LOCKWORM_SCENES_DIR) / "swim.json";
  EXPECT_NE(error_of(o).find("is not on agar"), std::string::npos);
  o.scene = fs::path(LOCKWORM_SCENES_DIR) / "crawl-neural.json";
  o.viscosities = {1e-3, 1e3};
  EXPECT_NE(error_of(o).find("--viscosities"), std::string::npos);
  o.viscosities = {};
  o.duration = 0.0;
  EXPECT_NE(error_of(o).find("--duration"), std::string::npos);
  o.duration = 1.0;
  o.scene = "no-such-scene.json";
  EXPECT_NE(error_of(o).find("--scene"), std::string::npos);
}

}  // namespace
}  // namespace lockworm::study
