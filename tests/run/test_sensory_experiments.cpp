// Sensory experiments end to end on the hls backend: harsh touch and tap
// during crawling, and the chemotaxis plate. Each checks what the stimulus
// does to the worm, or, where a behaviour does not emerge (chemotaxis), that
// the sensors follow the gradient the body actually crossed and that the
// summary's approach figures are the trajectory's own.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "run/run.hpp"
#include "scene/scene.hpp"
#include "stimuli/chemical.hpp"
#include "physics/model.hpp"

namespace lockworm::run {

using namespace lockworm::scene;
using namespace lockworm::stimuli;
using namespace lockworm::analysis;

namespace {

namespace fs = std::filesystem;

nlohmann::json scene_file(const std::string& name) {
  return nlohmann::json::parse(std::ifstream(fs::path(LOCKWORM_SCENES_DIR) / name));
}

// Runs `doc` and returns its summary; the outputs stay in `out`.
nlohmann::json run(const nlohmann::json& doc, const std::string& name, const fs::path& out) {
  RunOptions options;
  options.backend = "hls";
  run_scene(parse_scene(doc, name), out, options);
  return nlohmann::json::parse(std::ifstream(out / "summary.json"));
}

nlohmann::json response(const nlohmann::json& base, const char* name, const nlohmann::json& stimulus) {
  nlohmann::json doc = base;
  doc["run"]["duration_s"] = 8.0;
  doc["stimuli"] = nlohmann::json::array({stimulus});
  const fs::path out = fs::path(::testing::TempDir()) / (std::string("lockworm-sense-") + name);
  const nlohmann::json summary = run(doc, name, out);
  fs::remove_all(out);
  const nlohmann::json r = summary["stimuli"]["responses"][0];
  std::printf("%s: %s\n", name, r.dump().c_str());
  return r;
}

// FLP, felt at the head, reverses a forward crawl as ALM/AVM do.
TEST(SensoryExperiments, HarshTouchToTheHeadReversesAForwardCrawl) {
  const nlohmann::json r = response(scene_file("crawl-neural.json"), "harsh-head",
                                    {{"type", "harsh_touch"}, {"time_s", 4.0}, {"duration_s", 1.0}, {"position", 0.05}});
  ASSERT_FALSE(r["reversal_latency_s"].is_null());
  EXPECT_LT(r["reversal_latency_s"].get<double>(), 0.5);
  EXPECT_GT(r["speed_before_mm_per_s"].get<double>(), 0.0);
  EXPECT_LT(r["speed_during_mm_per_s"].get<double>(), 0.0);
}

// PVD, felt at the tail, turns a backward crawl into a forward one.
TEST(SensoryExperiments, HarshTouchToTheTailSendsABackwardCrawlForward) {
  const nlohmann::json r = response(scene_file("reverse-neural.json"), "harsh-tail",
                                    {{"type", "harsh_touch"}, {"time_s", 4.0}, {"duration_s", 2.0}, {"position", 0.9}});
  EXPECT_LT(r["speed_before_mm_per_s"].get<double>(), 0.0);
  EXPECT_GT(r["speed_during_mm_per_s"].get<double>(), 0.0);
}

std::vector<std::vector<double>> read_rows(const fs::path& file, std::vector<std::string>* header = nullptr) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  if (header) {
    std::istringstream h(line);
    for (std::string cell; std::getline(h, cell, ',');) header->push_back(cell);
  }
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::vector<double> values;
    for (std::string cell; std::getline(row, cell, ',');) values.push_back(std::stod(cell));
    rows.push_back(std::move(values));
  }
  return rows;
}

// Mean speed of the centroid along the body axis (tail -> head, the axis
// from the centroid to the head ring at `from`) over [from, to] in
// trajectory.csv (t, then x, y, z of every node, head ring first), mm/s.
double axial_speed_mm_per_s(const std::vector<std::vector<double>>& rows, int nodes_per_ring, double from,
                            double to) {
  std::size_t i = 0, j = 0;
  while (i < rows.size() && rows[i][0] < from) ++i;
  while (j + 1 < rows.size() && rows[j + 1][0] <= to) ++j;
  const auto centre = [&](std::size_t r, int nodes) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (int k = 0; k < nodes; ++k) c += Eigen::Vector2d(rows[r][1 + 3 * k], rows[r][2 + 3 * k]);
    return Eigen::Vector2d(c / nodes);
  };
  const int all = static_cast<int>((rows[i].size() - 1) / 3);
  const Eigen::Vector2d axis = (centre(i, nodes_per_ring) - centre(i, all)).normalized();
  return 1e3 * (centre(j, all) - centre(i, all)).dot(axis) / (rows[j][0] - rows[i][0]);
}

// A tap reaches every gentle touch neuron. ALM/AVM excite AVD, whose slow
// membrane (tau 1.5 s) holds AVA up for seconds after the tap, and RIM,
// following AVA, silences AVB: the worm reverses, for longer than the 0.2 s
// tap, then crawls forward again, as in Rankin's tap assays (measured, tap
// at 4 s, hls, at the scene's 4 ms physics step: -0.028 mm/s over 4.2-6 s,
// +0.155 mm/s over 7-8 s, a reversal of 0.066 mm). At 2 ms hls gave
// -0.023 mm/s and 0.056 mm, at 1 ms -0.059 mm/s; float -0.048 mm/s at 4 ms
// and -0.024 mm/s at 0.5 to 2 ms: the A-type neurons sit near their
// threshold, where the step and the rounding decide (docs/navigation.md),
// so the bounds ask for a reversal, not for that figure.
TEST(SensoryExperiments, TapReversesAForwardCrawlForLongerThanTheTap) {
  nlohmann::json doc = scene_file("crawl-neural.json");
  doc["run"]["duration_s"] = 8.0;
  doc["stimuli"] = nlohmann::json::array({{{"type", "tap"}, {"time_s", 4.0}, {"force_uN", 5.0}}});
  const fs::path out = fs::path(::testing::TempDir()) / "lockworm-sense-tap";
  const nlohmann::json summary = run(doc, "tap", out);
  const nlohmann::json r = summary["stimuli"]["responses"][0];
  std::printf("tap: %s\n", r.dump().c_str());
  const auto rows = read_rows(out / "trajectory.csv");
  fs::remove_all(out);
  ASSERT_FALSE(r["reversal_latency_s"].is_null());
  EXPECT_LT(r["reversal_latency_s"].get<double>(), 0.5);
  EXPECT_GT(r["speed_before_mm_per_s"].get<double>(), 0.0);
  const int ring = doc["worm"]["nodes_per_ring"].get<int>();
  const double after = axial_speed_mm_per_s(rows, ring, 4.2, 6.0);
  const double later = axial_speed_mm_per_s(rows, ring, 7.0, 8.0);
  std::printf("tap: %.3f mm/s over 4.2-6 s, %.3f mm/s over 7-8 s\n", after, later);
  EXPECT_LT(after, -0.015) << "still backward 1.8 s after the tap";
  EXPECT_GT(later, 0.03) << "forward again";
  // The summary's behaviour scores that one reversal: from the reversal
  // latency, ended within the run, nothing else (no turn).
  const nlohmann::json& reversals = summary["behaviour"]["reversals"];
  std::printf("reversals: %s\n", reversals.dump().c_str());
  ASSERT_EQ(reversals.size(), 1U);
  EXPECT_NEAR(reversals[0]["start_s"].get<double>(), 4.0 + r["reversal_latency_s"].get<double>(), 0.011);
  EXPECT_GT(reversals[0]["end_s"].get<double>(), 5.0);
  EXPECT_LT(reversals[0]["end_s"].get<double>(), 7.0);
  EXPECT_TRUE(reversals[0]["ended"].get<bool>());
  EXPECT_GT(reversals[0]["distance_mm"].get<double>(), 0.04);
  EXPECT_TRUE(summary["behaviour"]["turns"].empty());
  EXPECT_EQ(summary["behaviour"]["heading"]["time_s"].size(), 17U);  // 0, 0.5, ..., 8 s
}

// Repeated taps habituate, faster at short intervals than at long ones
// (Rankin et al. 1990): three 1 uN taps every 3 s and every 12 s, each
// answered by AVD, the anterior touch interneuron, whose peak depolarisation
// after each tap is read from neurons.csv. A swimming worm, since AVD hears
// only the touch neurons and water runs four times faster than agar. 1 uN
// keeps the touch neurons below saturation, so AVD's answer is graded.
std::vector<double> avd_peaks(double period_s, int taps) {
  nlohmann::json doc = scene_file("swim.json");
  doc["driver"]["backend"] = "hls";
  doc["run"]["duration_s"] = 1.0 + period_s * taps;
  doc["stimuli"] = nlohmann::json::array();
  for (int k = 0; k < taps; ++k)
    doc["stimuli"].push_back({{"type", "tap"}, {"time_s", 1.0 + period_s * k}, {"force_uN", 1.0}});
  const fs::path out = fs::path(::testing::TempDir()) / ("lockworm-sense-habituation-" + std::to_string(period_s));
  run(doc, "habituation", out);
  std::vector<std::string> header;
  const auto rows = read_rows(out / "neurons.csv", &header);
  fs::remove_all(out);
  const auto column = static_cast<std::size_t>(std::find(header.begin(), header.end(), "AVD_mV") - header.begin());
  std::vector<double> peaks(static_cast<std::size_t>(taps), -1e9);
  for (const auto& row : rows)
    for (int k = 0; k < taps; ++k) {
      const double onset = 1.0 + period_s * k;
      if (row[0] >= onset && row[0] < onset + 1.0)
        peaks[static_cast<std::size_t>(k)] = std::max(peaks[static_cast<std::size_t>(k)], row[column]);
    }
  std::printf("AVD peaks, taps every %.0f s:", period_s);
  for (double p : peaks) std::printf(" %.2f", p);
  std::printf(" mV\n");
  return peaks;
}

TEST(SensoryExperiments, RepeatedTapsHabituateFasterAtShortIntervals) {
  const std::vector<double> fast = avd_peaks(3.0, 3), slow = avd_peaks(12.0, 3);
  const double rest = -45.0;  // AVD's rest
  for (const auto* p : {&fast, &slow}) {
    EXPECT_GT((*p)[0], rest + 10.0) << "the first tap reaches AVD";
    EXPECT_LT((*p)[1], (*p)[0]);
    EXPECT_LT((*p)[2], (*p)[1]);
  }
  // The response left by the third tap, as a fraction of the first's
  // (measured: -11.4, -19.9, -30.6 mV every 3 s; -11.4, -20.6, -27.7 mV
  // every 12 s; the second tap 3 s on still rides on AVD's decay from the
  // first).
  EXPECT_LT((fast[2] - rest) / (fast[0] - rest), (slow[2] - rest) / (slow[0] - rest));
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= static_cast<double>(a.size());
  mb /= static_cast<double>(b.size());
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

// scenes/chemotaxis.json. Approach does not emerge: the motor circuit has no
// turning behaviour (no omega turns, no head steering), so a reversal
// cannot reorient the worm and it crawls past or away from the source
// (measured: from 2.12 mm to 4.21 mm in 20 s). What is checked: the
// summary's distances are those of the nose in trajectory.csv, and ASEL/ASER
// follow the concentration change the nose went through, computed here from
// the trajectory and the source's Gaussian.
TEST(SensoryExperiments, ChemotaxisPlateSensesTheGradientAndReportsTheApproach) {
  const nlohmann::json doc = scene_file("chemotaxis.json");
  const fs::path out = fs::path(::testing::TempDir()) / "lockworm-chemotaxis";
  const nlohmann::json summary = run(doc, "chemotaxis.json", out);
  const nlohmann::json r = summary["stimuli"]["responses"][0];
  std::printf("chemotaxis: %s\n", r.dump().c_str());

  const Scene scene = parse_scene(doc, "chemotaxis.json");
  const auto* found = stimuli::find_stimulus<stimuli::ChemicalSource>(scene.stimuli);
  ASSERT_NE(found, nullptr);
  const stimuli::ChemicalSource& source = *found;
  const physics::Model model = physics::Model::worm(scene.physics);
  const auto& head_ring = model.geometry().rings.front();
  const int around = model.geometry().surface_nodes_per_ring;
  const auto frames = read_rows(out / "trajectory.csv");
  std::vector<double> times, concentration;
  std::vector<Eigen::Vector2d> noses;
  for (const auto& f : frames) {
    Eigen::Vector2d nose = Eigen::Vector2d::Zero();
    for (int k = 0; k < around; ++k) {
      const auto n = static_cast<std::size_t>(head_ring[static_cast<std::size_t>(k)]);
      nose += Eigen::Vector2d(f[1 + 3 * n], f[2 + 3 * n]);
    }
    nose /= around;
    times.push_back(f[0]);
    noses.push_back(nose);
    const double d = (nose - source.at).norm();
    concentration.push_back(source.peak_mM * std::exp(-d * d / (2 * source.sigma_m * source.sigma_m)));
  }
  // Trajectory rows are rounded to 9 digits: micrometre-level agreement.
  EXPECT_NEAR(r["initial_distance_mm"].get<double>(), 1e3 * (noses.front() - source.at).norm(), 1e-4);
  EXPECT_NEAR(r["final_distance_mm"].get<double>(), 1e3 * (noses.back() - source.at).norm(), 1e-4);
  EXPECT_NEAR(r["approach_mm"].get<double>(),
              1e3 * ((noses.front() - source.at).norm() - (noses.back() - source.at).norm()), 1e-4);
  EXPECT_NEAR(r["final_mM"].get<double>(), concentration.back(), 1e-6);

  // ASEL - ASER against the change over the last half second. The neuron
  // rows are per neural step (1 ms), the trajectory every 10 ms.
  std::vector<std::string> header;
  const auto neurons = read_rows(out / "neurons.csv", &header);
  const auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t asel = column("ASEL_mV"), aser = column("ASER_mV");
  ASSERT_LT(aser, header.size());
  std::vector<double> sensed, change;
  const std::size_t back = 50;  // frames: 0.5 s
  for (std::size_t k = back; k < times.size(); ++k) {
    const auto row = static_cast<std::size_t>(std::llround(times[k] / 1e-3));
    if (row >= neurons.size()) break;
    sensed.push_back(neurons[row][asel] - neurons[row][aser]);
    change.push_back(concentration[k] - concentration[k - back]);
  }
  const double rho = correlation(sensed, change);
  std::printf("chemotaxis: correlation of ASEL - ASER with the 0.5 s concentration change: %.3f\n", rho);
  EXPECT_GT(rho, 0.7);
  fs::remove_all(out);
}

}  // namespace
}  // namespace lockworm::run
