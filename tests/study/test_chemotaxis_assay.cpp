// The plate assays (study/plate_assay.hpp). `lockworm bench chemotaxis`
// (study/chemotaxis.hpp), cut to
// three worms of 1.5 s: the index is the CSV's own scores counted as
// Bargmann et al. 1993 count them, each score follows from the final
// distances and the radius, the headings come from the seed alone (the
// same seed gives the same bytes, another seed other headings), the SVG
// draws one track per worm, and bad options are refused by name. The full
// assay (10 worms, 60 s) is a benchmark; its figures are in
// docs/navigation.md. `lockworm bench thermotaxis` likewise: its figures are
// the track's own temperatures on the scene's gradient.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "study/chemotaxis.hpp"
#include "study/thermotaxis.hpp"
#include "study/tradeoffs.hpp"

namespace lockworm::study {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  return fs::path(::testing::TempDir()) / ("lockworm-chemotaxis-test-" + std::to_string(::getpid()) + "-" + name);
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

ChemotaxisOptions short_assay(const std::string& name) {
  ChemotaxisOptions o;
  o.scene = fs::path(LOCKWORM_SCENES_DIR) / "chemotaxis.json";
  o.worms = 3;
  o.duration = 1.5;
  o.csv = scratch(name + ".csv");
  o.svg = scratch(name + ".svg");
  return o;
}

TEST(ChemotaxisAssay, TheIndexCountsTheScoresAndTheHeadingsComeFromTheSeed) {
  const ChemotaxisOptions o = short_assay("a");
  const ChemotaxisResult r = run_chemotaxis(o);
  ASSERT_EQ(r.worms.size(), 3u);
  int sum = 0;
  for (const ChemotaxisWorm& w : r.worms) {
    EXPECT_GE(w.heading_deg, 0.0);
    EXPECT_LT(w.heading_deg, 360.0);
    ASSERT_GE(w.t.size(), 15u);  // a frame every 0.1 s
    EXPECT_NEAR(w.final_distance_mm, std::hypot(w.x_mm.back() - r.source_mm[0], w.y_mm.back() - r.source_mm[1]), 1e-9);
    EXPECT_LE(w.closest_distance_mm, w.final_distance_mm);
    const int expected = w.final_distance_mm <= o.score_radius_mm           ? 1
                         : w.final_control_distance_mm <= o.score_radius_mm ? -1
                                                                            : 0;
    EXPECT_EQ(w.score, expected);
    sum += w.score;
  }
  EXPECT_DOUBLE_EQ(r.index, sum / 3.0);
  // The control point is the source mirrored through the start.
  EXPECT_NEAR(r.control_mm[0] + r.source_mm[0], 2.0 * r.start_mm[0], 1e-12);
  EXPECT_NEAR(r.control_mm[1] + r.source_mm[1], 2.0 * r.start_mm[1], 1e-12);
  // The CSV: its header, one row per worm.
  std::istringstream csv(slurp(o.csv));
  std::string header, line;
  std::getline(csv, header);
  std::string expected_header;
  for (const std::string& c : chemotaxis_csv_columns()) expected_header += (expected_header.empty() ? "" : ",") + c;
  EXPECT_EQ(header, expected_header);
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 3);
  // One track per worm in the picture.
  const std::string svg = slurp(o.svg);
  std::size_t paths = 0;
  for (std::size_t at = svg.find("<path"); at != std::string::npos; at = svg.find("<path", at + 1)) ++paths;
  EXPECT_EQ(paths, 3u);

  // The same seed gives the same bytes; another seed other headings.
  ChemotaxisOptions again = short_assay("b");
  run_chemotaxis(again);
  EXPECT_EQ(slurp(again.csv), slurp(o.csv));
  ChemotaxisOptions other = short_assay("c");
  other.seed = 2;
  other.worms = 1;
  EXPECT_NE(run_chemotaxis(other).worms[0].heading_deg, r.worms[0].heading_deg);
  for (const char* n : {"a", "b", "c"}) fs::remove(scratch(std::string(n) + ".csv")), fs::remove(scratch(std::string(n) + ".svg"));
}

TEST(ChemotaxisAssay, BadOptionsAreRefusedByName) {
  const auto message = [](const ChemotaxisOptions& o) {
    try {
      run_chemotaxis(o);
    } catch (const StudyError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  ChemotaxisOptions o = short_assay("bad");
  o.scene = fs::path(LOCKWORM_SCENES_DIR) / "crawl-neural.json";
  EXPECT_NE(message(o).find("--scene: "), std::string::npos);
  EXPECT_NE(message(o).find("has no chemical source"), std::string::npos);
  o = short_assay("bad");
  o.worms = 0;
  EXPECT_NE(message(o).find("--worms: 0 is not allowed"), std::string::npos);
  o = short_assay("bad");
  o.csv = scratch("no-such-folder") / "x.csv";
  EXPECT_NE(message(o).find("no-such-folder"), std::string::npos);
  EXPECT_FALSE(fs::exists(scratch("bad.svg")));
}

TEST(ThermotaxisAssay, ItsFiguresAreTheTracksTemperaturesOnTheGradient) {
  ThermotaxisOptions o;
  o.scene = fs::path(LOCKWORM_SCENES_DIR) / "thermotaxis.json";
  o.worms = 2;
  o.duration = 1.5;
  o.csv = scratch("t.csv");
  o.svg = scratch("t.svg");
  const ThermotaxisResult r = run_thermotaxis(o);
  ASSERT_EQ(r.worms.size(), 2u);
  EXPECT_EQ(r.preferred_C, 20.0);
  // scenes/thermotaxis.json: 18 C at the origin, 1 C per mm along +x.
  const auto T = [](double x_mm) { return 18.0 + x_mm; };
  double start = 0.0, end = 0.0;
  for (const ThermotaxisWorm& w : r.worms) {
    EXPECT_NEAR(w.start_C, T(w.x_mm.front()), 1e-9);
    EXPECT_NEAR(w.final_C, T(w.x_mm.back()), 1e-9);
    double closest = 1e300;
    for (double x : w.x_mm) closest = std::min(closest, std::abs(T(x) - 20.0));
    EXPECT_NEAR(w.closest_K, closest, 1e-9);
    EXPECT_EQ(w.ended_in_band, std::abs(w.final_C - 20.0) <= o.band_K);
    start += std::abs(w.start_C - 20.0) / 2.0;
    end += std::abs(w.final_C - 20.0) / 2.0;
  }
  EXPECT_NEAR(r.mean_start_offset_K, start, 1e-9);
  EXPECT_NEAR(r.mean_final_offset_K, end, 1e-9);
  const std::string svg = slurp(o.svg);
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos) << "the isotherm band is drawn";
  fs::remove(o.csv), fs::remove(o.svg);

  ThermotaxisOptions bad = o;
  bad.scene = fs::path(LOCKWORM_SCENES_DIR) / "chemotaxis.json";
  try {
    run_thermotaxis(bad);
    ADD_FAILURE() << "a scene without a temperature field was accepted";
  } catch (const StudyError& e) {
    EXPECT_NE(std::string(e.what()).find("has no temperature field"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lockworm::study
