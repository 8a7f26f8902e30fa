// The tap habituation assay (`lockworm bench habituation`, issue 16 item 4),
// after Rankin, Beck & Chiba 1990: trains of taps at two or more
// inter-stimulus intervals, scored on what the worm does, not on a neuron.
// Each worm is its own run of one forward-crawling scene with a train of
// equal taps (in place of the scene's own stimuli); a tap's response is the distance the worm reverses in the
// reversals (analysis/behaviour.hpp, the run's summary) that start within
// `window_s` after it. How far a tap reverses the worm depends on the
// phase of the crawl it meets, so each worm's train starts a fraction of a
// second later than the one before (worm k of N at first_tap_s + k / N s:
// one second spans about one crawl cycle), and each tap's response is the
// mean over the worms. Habituation is the mean response of taps 2..n
// relative to the first. Writes a CSV of every worm's every tap and an SVG
// of the mean response against the tap's number, one line per interval.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace lockworm::study {

struct HabituationOptions {
  std::filesystem::path scene = "scenes/crawl-neural.json";  // a neural scene that crawls forward
  std::vector<double> intervals_s = {10.0, 40.0};            // onset to onset
  int taps = 6;
  double force_uN = 2.0;    // below the 5 uN at which the touch neurons saturate (docs/navigation.md)
  int worms = 5;
  double first_tap_s = 3.0;  // the crawl has settled by then
  double window_s = 2.0;     // a reversal starting this soon after a tap is its response
  std::string backend = "hls";
  std::filesystem::path csv = "habituation.csv";
  std::filesystem::path svg = "habituation.svg";
  std::function<void(const std::string&)> on_progress;  // one line per finished worm
};

struct HabituationSeries {
  double interval_s = 0.0;
  std::vector<std::vector<double>> reversal_mm;  // [worm][tap]
  std::vector<double> mean_mm;                   // [tap], over the worms
  double retained = 0.0;  // mean of taps 2..n over the first tap's mean
};

struct HabituationResult {
  std::vector<HabituationSeries> series;  // in the order of intervals_s
};

// Runs the assay and writes the CSV and the SVG. Throws StudyError
// (study/tradeoffs.hpp) naming the option for a bad option or a scene that
// is not neural.
HabituationResult run_habituation(const HabituationOptions& options);

// The CSV's header, in column order (the tests check it).
const std::vector<std::string>& habituation_csv_columns();

}  // namespace lockworm::study
