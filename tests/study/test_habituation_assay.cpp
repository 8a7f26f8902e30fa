// `lockworm bench habituation` (study/habituation.hpp), cut to two worms,
// two taps and intervals of 2 and 4 s: the CSV holds every worm's every tap
// at the times the assay promises (each worm's train 1/N s after the one
// before), the means and the retained fraction are the CSV's own numbers,
// the same options give the same bytes, and bad options are refused by
// name. The full assay (5 worms, 6 taps every 10 and every 40 s) is a
// benchmark; its figures are in docs/navigation.md.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "study/habituation.hpp"
#include "study/tradeoffs.hpp"

namespace lockworm::study {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  return fs::path(::testing::TempDir()) / ("lockworm-habituation-test-" + std::to_string(::getpid()) + "-" + name);
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

HabituationOptions short_assay(const std::string& name) {
  HabituationOptions o;
  o.scene = fs::path(LOCKWORM_SCENES_DIR) / "crawl-neural.json";
  o.intervals_s = {2.0, 4.0};
  o.taps = 2;
  o.worms = 2;
  o.csv = scratch(name + ".csv");
  o.svg = scratch(name + ".svg");
  return o;
}

TEST(HabituationAssay, EveryTapOfEveryWormIsInTheCsvAndTheMeansAreItsOwn) {
  const HabituationOptions o = short_assay("a");
  const HabituationResult r = run_habituation(o);
  ASSERT_EQ(r.series.size(), 2u);
  std::istringstream csv(slurp(o.csv));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "interval_s,worm,tap,time_s,reversal_mm");
  for (const HabituationSeries& s : r.series) {
    ASSERT_EQ(s.reversal_mm.size(), 2u);
    ASSERT_EQ(s.mean_mm.size(), 2u);
    for (int worm = 0; worm < 2; ++worm)
      for (int tap = 0; tap < 2; ++tap) {
        ASSERT_TRUE(std::getline(csv, line));
        std::istringstream row(line);
        std::string cell;
        std::vector<double> v;
        while (std::getline(row, cell, ',')) v.push_back(std::stod(cell));
        ASSERT_EQ(v.size(), 5u) << line;
        EXPECT_EQ(v[0], s.interval_s);
        EXPECT_EQ(v[1], worm);
        EXPECT_EQ(v[2], tap + 1);
        EXPECT_NEAR(v[3], 3.0 + worm / 2.0 + tap * s.interval_s, 1e-9) << "worm k of N starts k / N s later";
        EXPECT_NEAR(v[4], s.reversal_mm[static_cast<std::size_t>(worm)][static_cast<std::size_t>(tap)], 1e-5);
        EXPECT_GE(v[4], 0.0);
      }
    for (int tap = 0; tap < 2; ++tap)
      EXPECT_DOUBLE_EQ(s.mean_mm[static_cast<std::size_t>(tap)],
                       s.reversal_mm[0][static_cast<std::size_t>(tap)] / 2 + s.reversal_mm[1][static_cast<std::size_t>(tap)] / 2);
    ASSERT_GT(s.mean_mm[0], 0.0) << "a 2 uN tap reverses a forward crawl";
    EXPECT_DOUBLE_EQ(s.retained, s.mean_mm[1] / s.mean_mm[0]);
  }
  EXPECT_FALSE(std::getline(csv, line)) << "one row per worm and tap";
  const std::string svg = slurp(o.svg);
  EXPECT_NE(svg.find("every 2 s"), std::string::npos);
  EXPECT_NE(svg.find("every 4 s"), std::string::npos);
  // The same options, the same bytes.
  HabituationOptions again = short_assay("b");
  again.intervals_s = {4.0};
  run_habituation(again);
  std::istringstream first(slurp(o.csv)), second(slurp(again.csv));
  std::string a, b;
  std::getline(second, b);  // header
  while (std::getline(first, a))
    if (a.rfind("4,", 0) == 0) {
      ASSERT_TRUE(std::getline(second, b));
      EXPECT_EQ(a, b);
    }
  for (const char* n : {"a", "b"}) {
    fs::remove(scratch(std::string(n) + ".csv"));
    fs::remove(scratch(std::string(n) + ".svg"));
  }
}

// Rankin, Beck & Chiba 1990: the response to taps habituates faster at
// short inter-stimulus intervals. The assay as `lockworm bench habituation`
// runs it (five worms, six 2 uN taps every 10 s and every 40 s), scored on
// the reversals alone (measured: taps 2-6 keep 84 % of the first tap's
// reversal every 10 s and 122 % every 40 s). A tap's reversal depends on
// the phase of the crawl it meets as much as on the felt level, so fewer
// worms or taps let the phase decide (three worms and four taps: 97 % and
// 130 %). About 80 s of CPU.
TEST(HabituationAssay, ShortIntervalsHabituateTheReversalMoreThanLongOnes) {
  HabituationOptions o = short_assay("order");
  const HabituationOptions defaults;
  o.intervals_s = defaults.intervals_s;
  o.worms = defaults.worms;
  o.taps = defaults.taps;
  const HabituationResult r = run_habituation(o);
  ASSERT_EQ(r.series.size(), 2u);
  std::printf("taps every 10 s keep %.3f, every 40 s %.3f of the first reversal\n", r.series[0].retained,
              r.series[1].retained);
  EXPECT_GT(r.series[0].mean_mm[0], 0.05) << "the first tap reverses the worm";
  EXPECT_LT(r.series[0].retained, 0.9) << "taps every 10 s habituate";
  EXPECT_LT(r.series[0].retained, r.series[1].retained) << "short intervals habituate more than long ones";
  fs::remove(o.csv);
  fs::remove(o.svg);
}

TEST(HabituationAssay, BadOptionsAreRefusedByName) {
  const auto message = [](const HabituationOptions& o) {
    try {
      run_habituation(o);
    } catch (const StudyError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  HabituationOptions o = short_assay("bad");
  o.intervals_s = {1.0};
  EXPECT_NE(message(o).find("--intervals: 1 s is not allowed"), std::string::npos) << message(o);
  o = short_assay("bad");
  o.intervals_s.clear();
  EXPECT_NE(message(o).find("--intervals: none given"), std::string::npos);
  o = short_assay("bad");
  o.taps = 1;
  EXPECT_NE(message(o).find("--taps: 1 is not allowed; allowed: 2..100"), std::string::npos);
  o = short_assay("bad");
  o.worms = 0;
  EXPECT_NE(message(o).find("--worms: 0 is not allowed"), std::string::npos);
  o = short_assay("bad");
  o.force_uN = 0.0;
  EXPECT_NE(message(o).find("--force: 0 uN is not allowed"), std::string::npos);
  o = short_assay("bad");
  o.scene = fs::path(LOCKWORM_SCENES_DIR) / "seed-crawl.json";
  EXPECT_NE(message(o).find("needs a neural scene"), std::string::npos);
  o = short_assay("bad");
  o.csv = scratch("no-such-folder") / "x.csv";
  EXPECT_NE(message(o).find("no-such-folder"), std::string::npos);
  EXPECT_FALSE(fs::exists(scratch("bad.svg")));
}

}  // namespace
}  // namespace lockworm::study
