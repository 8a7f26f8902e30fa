// A stimulus kind: something outside the body that the worm's receptors are
// exposed to during a run. Each kind lives in its own file of stimuli/ and
// is registered once in stimuli/registry.cpp with its scene "type": the
// scene reads it through the registry, the bridge's sensory encoder samples
// what it exposes the worm to at every neural step, and the run logs its
// onsets and measures its response. Stimuli are sensed, not pushed: the body
// feels no extra force (docs/scene.md). They hold no state: what they expose
// the worm to is a function of the time and the nose's position.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/record.hpp"
#include "neural/circuits.hpp"
#include "scene/reader.hpp"

namespace lockworm::stimuli {

// What the receptors are exposed to at one sample, in physical units,
// before any sensory neuron adapts to it. Each stimulus adds its share.
struct Exposure {
  double gentle_anterior_uN = 0.0;   // ALM, AVM
  double gentle_posterior_uN = 0.0;  // PLM, PVM
  double harsh_anterior_uN = 0.0;    // FLP
  double harsh_posterior_uN = 0.0;   // PVD
  double attractant_mM = 0.0;        // at the nose
  double repellent_mM = 0.0;
  std::optional<double> temperature_C;  // at the nose, when the plate has a thermal field
  double preferred_C = 20.0;            // the cultivation temperature of that field
  bool operator==(const Exposure&) const = default;
};

// Where and when the worm is sampled: the nose is the head's ring centre.
struct Sample {
  double t = 0.0;
  double dt = 0.0;  // the neural step this sample stands for: [t, t + dt)
  Eigen::Vector2d nose = Eigen::Vector2d::Zero();
};

class Stimulus {
 public:
  virtual ~Stimulus() = default;
  // The scene's "type" of this stimulus.
  virtual std::string type() const = 0;
  // The "kind" column of stimuli.csv (the type, or a finer name).
  virtual std::string label() const { return type(); }
  virtual void expose(const Sample& sample, Exposure& exposure) const = 0;
  // The senses it can drive: only they get a sensory channel.
  virtual std::vector<neural::Sense> senses() const = 0;
  // [onset, end) of a timed stimulus; none for a field, on from the start.
  virtual std::optional<std::pair<double, double>> window() const { return std::nullopt; }
  // The position, force_uN, x_mm, y_mm columns of its stimuli.csv rows
  // (empty where they do not apply).
  struct LogColumns {
    std::optional<double> position, force_uN, x_mm, y_mm;
  };
  virtual LogColumns log_columns() const = 0;
  // What it did, measured on the recorded midlines (the summary's entry).
  virtual nlohmann::json response(const analysis::MidlineRecord& frames) const = 0;
};

using StimulusList = std::vector<std::shared_ptr<const Stimulus>>;

// The sum of what every stimulus exposes the worm to at `sample`.
Exposure exposure(const StimulusList& stimuli, const Sample& sample);

// Whether a timed stimulus acts at t (half-open window); a field always does.
bool active(const Stimulus& stimulus, double t);

// One registered kind: its scene "type" and how it is read from its
// stimuli[] element (the "type" key is already read).
struct StimulusKind {
  const char* type;
  std::shared_ptr<const Stimulus> (*read)(scene::Reader& element);
};
const std::vector<StimulusKind>& stimulus_kinds();

// Reads one stimuli[] element: its "type" (default "touch"), then its kind's keys.
std::shared_ptr<const Stimulus> read_stimulus(scene::Reader& element);

// The first stimulus of kind T, or nullptr (tests, and kinds that a scene
// may hold only once).
template <typename T>
const T* find_stimulus(const StimulusList& stimuli) {
  for (const auto& s : stimuli)
    if (const auto* t = dynamic_cast<const T*>(s.get())) return t;
  return nullptr;
}

}  // namespace lockworm::stimuli
