// Sensory experiments end to end on the hls backend: harsh touch and tap
// during crawling, and the chemotaxis plate. Each checks what the stimulus
// does to the worm, or, where a behaviour does not emerge (chemotaxis), that
// the sensors follow the gradient the body actually crossed and that the
// summary's approach figures are the trajectory's own.
#include <gtest/gtest.h>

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

// A tap reaches every gentle touch neuron. With PLM and PVM opposing ALM
// and AVM, the anterior cells only just win: the worm slows (measured 0.26
// to 0.13 mm/s at 5 uN) but does not reverse, unlike the mostly-reversal
// tap response of Rankin's assays. The test checks what happens.
TEST(SensoryExperiments, TapSlowsAForwardCrawl) {
  const nlohmann::json r =
      response(scene_file("crawl-neural.json"), "tap", {{"type", "tap"}, {"time_s", 4.0}, {"force_uN", 5.0}});
  EXPECT_GT(r["speed_before_mm_per_s"].get<double>(), 0.0);
  EXPECT_LT(r["speed_during_mm_per_s"].get<double>(), 0.7 * r["speed_before_mm_per_s"].get<double>());
}

// The summary scores the reversal a held touch of the head evokes
// (scenes/touch-anterior.json: 2 uN from 4 to 7 s): one reversal, starting
// at the reversal latency the stimulus response measures, over a second
// long (measured: 4.12 to 5.49 s, after which the worm barely moves until
// the touch ends) and ended by forward crawling before the run ends at 8 s.
TEST(SensoryExperiments, ATouchEvokedReversalIsScoredInTheSummary) {
  const fs::path out = fs::path(::testing::TempDir()) / "lockworm-sense-scored";
  const nlohmann::json summary = run(scene_file("touch-anterior.json"), "touch-anterior", out);
  fs::remove_all(out);
  const nlohmann::json& reversals = summary["behaviour"]["reversals"];
  std::printf("reversals: %s\n", reversals.dump().c_str());
  ASSERT_EQ(reversals.size(), 1U);
  const nlohmann::json& r = reversals[0];
  const double latency = summary["stimuli"]["responses"][0]["reversal_latency_s"].get<double>();
  EXPECT_NEAR(r["start_s"].get<double>(), 4.0 + latency, 0.011);
  EXPECT_GT(r["end_s"].get<double>(), r["start_s"].get<double>() + 1.0);
  EXPECT_LT(r["end_s"].get<double>(), 8.0);
  EXPECT_TRUE(r["ended"].get<bool>());
  EXPECT_GT(r["distance_mm"].get<double>(), 0.05);
  EXPECT_TRUE(summary["behaviour"]["turns"].empty());
  EXPECT_EQ(summary["behaviour"]["heading"]["time_s"].size(), 17U);  // 0, 0.5, ..., 8 s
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
