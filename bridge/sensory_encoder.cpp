#include "bridge/sensory_encoder.hpp"

#include <algorithm>
#include <iterator>
#include <stdexcept>

namespace lockworm::bridge {

SensoryEncoder::SensoryEncoder(const physics::Model& model, const neural::Circuit& circuit, const SensoryParams& params)
    : model_(model), circuit_(circuit), params_(params), segments_(model.muscles().segments) {
  for (const neural::Proprioceptor& p : circuit.proprioceptors) {
    std::vector<int> field;
    for (int s = 0; s < segments_; ++s) {
      const double centre = (s + 0.5) / segments_;
      if (centre >= p.from && centre <= p.to) field.push_back(s);
    }
    // A field shorter than a segment still senses the segment it lies in.
    if (field.empty())
      field.push_back(std::clamp(static_cast<int>(0.5 * (p.from + p.to) * segments_), 0, segments_ - 1));
    fields_.push_back(std::move(field));
  }
}

void SensoryEncoder::segment_strain(const physics::State& state, std::vector<double>& dorsal,
                                    std::vector<double>& ventral) const {
  dorsal.assign(static_cast<std::size_t>(segments_), 0.0);
  ventral.assign(static_cast<std::size_t>(segments_), 0.0);
  std::vector<int> nd(static_cast<std::size_t>(segments_), 0), nv(static_cast<std::size_t>(segments_), 0);
  for (const physics::Spring& s : model_.geometry().springs) {
    if (s.kind != physics::SpringKind::longitudinal || s.quadrant == physics::Quadrant::none || s.segment < 0) continue;
    const double len = (state.x.segment<3>(3 * s.a) - state.x.segment<3>(3 * s.b)).norm();
    const double strain = len / s.rest_length - 1.0;
    const auto seg = static_cast<std::size_t>(s.segment);
    if (s.quadrant == physics::Quadrant::dl || s.quadrant == physics::Quadrant::dr) {
      dorsal[seg] += strain;
      ++nd[seg];
    } else {
      ventral[seg] += strain;
      ++nv[seg];
    }
  }
  for (std::size_t i = 0; i < dorsal.size(); ++i) {
    if (nd[i] > 0) dorsal[i] /= nd[i];
    if (nv[i] > 0) ventral[i] /= nv[i];
  }
}

namespace {

using neural::Sense;
using stimuli::Exposure;

// One row per sense: its gain in the scene's driver.senses, and its level
// from the exposure and the adapted levels. Adding a sense adds a row.
struct SenseKind {
  Sense sense;
  double neural::SenseGains::*gain;
  double (*level)(const Exposure&, const Adaptation&);
};

const SenseKind kSenses[] = {
    // Gentle touch as far as the touch neurons' habituation lets it through.
    {Sense::gentle_touch_anterior, &neural::SenseGains::touch_mV_per_uN,
     [](const Exposure& e, const Adaptation& a) { return e.gentle_anterior_uN * a.touch_anterior; }},
    {Sense::gentle_touch_posterior, &neural::SenseGains::touch_mV_per_uN,
     [](const Exposure& e, const Adaptation& a) { return e.gentle_posterior_uN * a.touch_posterior; }},
    {Sense::harsh_touch_anterior, &neural::SenseGains::harsh_touch_mV_per_uN,
     [](const Exposure& e, const Adaptation&) { return e.harsh_anterior_uN; }},
    {Sense::harsh_touch_posterior, &neural::SenseGains::harsh_touch_mV_per_uN,
     [](const Exposure& e, const Adaptation&) { return e.harsh_posterior_uN; }},
    // ASEL is an ON cell, ASER an OFF cell (Suzuki et al. 2008).
    {Sense::attractant_rise, &neural::SenseGains::attractant_mV_per_mM,
     [](const Exposure& e, const Adaptation& a) { return e.attractant_mM - a.attractant_mM; }},
    {Sense::attractant_fall, &neural::SenseGains::attractant_mV_per_mM,
     [](const Exposure& e, const Adaptation& a) { return a.attractant_mM - e.attractant_mM; }},
    {Sense::repellent, &neural::SenseGains::repellent_mV_per_mM,
     [](const Exposure& e, const Adaptation&) { return e.repellent_mM; }},
    // Away from the preferred temperature is positive: warming above it,
    // cooling below it.
    {Sense::warmth, &neural::SenseGains::warmth_mV_per_K,
     [](const Exposure& e, const Adaptation& a) {
       if (!e.temperature_C) return 0.0;
       const double away = *e.temperature_C >= e.preferred_C ? 1.0 : -1.0;
       return away * (*e.temperature_C - a.temperature_C);
     }},
};
static_assert(std::size(kSenses) == neural::kSenseCount, "one row per sense");

const SenseKind& kind_of(Sense s) {
  for (const SenseKind& k : kSenses)
    if (k.sense == s) return k;
  throw std::invalid_argument("sense without a row in kSenses");
}

}  // namespace

double SensoryEncoder::gain(Sense sense) const { return params_.senses.*kind_of(sense).gain; }

SenseLevels SensoryEncoder::sense(const Exposure& e, double dt) {
  const double temperature = e.temperature_C.value_or(0.0);
  if (!adaptation_.started) {  // no step change at the first sample
    adaptation_.attractant_mM = e.attractant_mM;
    adaptation_.temperature_C = temperature;
    adaptation_.started = true;
  }
  SenseLevels levels{};
  for (const SenseKind& k : kSenses) level(levels, k.sense) = k.level(e, adaptation_);
  const double lag = std::min(1.0, dt / params_.senses.adaptation_tau_s);
  adaptation_.attractant_mM += lag * (e.attractant_mM - adaptation_.attractant_mM);
  adaptation_.temperature_C += lag * (temperature - adaptation_.temperature_C);
  // Habituation: a decrement as each touch ends, so that a touch is felt
  // with one level throughout and the next one weaker; recovery at every
  // sample.
  const neural::SenseGains& g = params_.senses;
  const double recover = std::min(1.0, dt / g.touch_recovery_tau_s);
  const auto habituate = [&](double force, double& response, bool& touched) {
    if (force <= 0.0 && touched) response *= 1.0 - g.touch_habituation;
    touched = force > 0.0;
    response += recover * (1.0 - response);
  };
  habituate(e.gentle_anterior_uN, adaptation_.touch_anterior, adaptation_.touched_anterior);
  habituate(e.gentle_posterior_uN, adaptation_.touch_posterior, adaptation_.touched_posterior);
  return levels;
}

void SensoryEncoder::encode(const physics::State& state, const SenseLevels& senses, std::vector<double>& drive) const {
  drive.assign(circuit_.network.neurons.size(), 0.0);
  std::vector<double> dorsal, ventral;
  segment_strain(state, dorsal, ventral);
  for (std::size_t i = 0; i < circuit_.proprioceptors.size(); ++i) {
    const neural::Proprioceptor& p = circuit_.proprioceptors[i];
    // Stretch of the sensed side relative to the opposite side: the bending
    // signal, without the common-mode shortening of the whole body.
    const std::vector<double>& own = p.ventral ? ventral : dorsal;
    const std::vector<double>& other = p.ventral ? dorsal : ventral;
    double sum = 0.0;
    for (int s : fields_[i]) sum += 0.5 * (own[static_cast<std::size_t>(s)] - other[static_cast<std::size_t>(s)]);
    const double gain = p.gain_mV.value_or(params_.stretch_gain_mV);
    drive[static_cast<std::size_t>(p.neuron)] += gain * sum / static_cast<double>(fields_[i].size());
  }
  for (const neural::SensoryNeuron& t : circuit_.sensors)
    drive[static_cast<std::size_t>(t.neuron)] += gain(t.sense) * level(senses, t.sense);
  const std::vector<int>& command = params_.command > 0   ? circuit_.forward_command
                                    : params_.command < 0 ? circuit_.backward_command
                                                          : std::vector<int>{};
  for (int n : command) drive[static_cast<std::size_t>(n)] += params_.command_mV;
}

}  // namespace lockworm::bridge
