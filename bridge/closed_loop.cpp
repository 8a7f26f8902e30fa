#include "bridge/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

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

double SensoryEncoder::gain(neural::Sense sense) const {
  switch (sense) {
    case neural::Sense::gentle_touch_anterior:
    case neural::Sense::gentle_touch_posterior: return params_.senses.touch_mV_per_uN;
    case neural::Sense::harsh_touch_anterior:
    case neural::Sense::harsh_touch_posterior: return params_.senses.harsh_touch_mV_per_uN;
    case neural::Sense::attractant_rise:
    case neural::Sense::attractant_fall: return params_.senses.attractant_mV_per_mM;
    case neural::Sense::repellent: return params_.senses.repellent_mV_per_mM;
    case neural::Sense::warmth: return params_.senses.warmth_mV_per_K;
  }
  return 0.0;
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
    drive[static_cast<std::size_t>(p.neuron)] += params_.stretch_gain_mV * sum / static_cast<double>(fields_[i].size());
  }
  for (const neural::SensoryNeuron& t : circuit_.sensors)
    drive[static_cast<std::size_t>(t.neuron)] += gain(t.sense) * level(senses, t.sense);
  const std::vector<int>& command = params_.command > 0   ? circuit_.forward_command
                                    : params_.command < 0 ? circuit_.backward_command
                                                          : std::vector<int>{};
  for (int n : command) drive[static_cast<std::size_t>(n)] += params_.command_mV;
}

ClosedLoop::ClosedLoop(const physics::Model& model, physics::State& state, physics::Stepper& stepper,
                       engine::NeuralBackend& backend, const SensoryEncoder& encoder, const LoopSettings& settings,
                       const stimuli::Environment* environment)
    : model_(model),
      state_(state),
      stepper_(stepper),
      backend_(backend),
      encoder_(encoder),
      settings_(settings),
      environment_(environment) {
  applied_ = physics::VecX::Zero(anatomy::kMuscleCount);
  next_ = physics::VecX::Zero(anatomy::kMuscleCount);
}

void ClosedLoop::restore(const LoopSnapshot& s) {
  if (s.applied.size() != applied_.size() || s.next.size() != next_.size())
    throw std::invalid_argument("ClosedLoop::restore: theta has " + std::to_string(s.applied.size()) + " and " +
                                std::to_string(s.next.size()) + " entries, expected " +
                                std::to_string(applied_.size()));
  applied_ = s.applied;
  next_ = s.next;
  steps_ = s.steps;
  mechanical_ = s.mechanical;
  attractant_adapted_mM_ = s.attractant_adapted_mM;
  temperature_adapted_C_ = s.temperature_adapted_C;
  adapted_ = s.adapted;
  impulses_ = s.impulses;
}

void ClosedLoop::add_impulse(int neuron, double mV) { impulses_.emplace_back(neuron, mV); }

namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace

double noise_sample(std::uint64_t seed, std::uint64_t step, std::uint64_t neuron) {
  const std::uint64_t key = splitmix64(splitmix64(seed) ^ step) ^ (neuron * 0xD1B54A32D192ED03ull);
  const std::uint64_t a = splitmix64(key), b = splitmix64(key ^ 0xA5A5A5A5A5A5A5A5ull);
  // 53-bit uniforms in (0, 1] and [0, 1).
  const double u1 = (static_cast<double>(a >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = static_cast<double>(b >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

void ClosedLoop::sample_senses() {
  senses_.fill(0.0);
  level(senses_, neural::Sense::gentle_touch_anterior) = mechanical_.gentle_anterior_uN;
  level(senses_, neural::Sense::gentle_touch_posterior) = mechanical_.gentle_posterior_uN;
  level(senses_, neural::Sense::harsh_touch_anterior) = mechanical_.harsh_anterior_uN;
  level(senses_, neural::Sense::harsh_touch_posterior) = mechanical_.harsh_posterior_uN;
  if (!environment_) return;
  const physics::Vec3 nose = physics::ring_centres(model_, state_.x).front();
  const Eigen::Vector2d at(nose.x(), nose.y());
  const double c = environment_->has_attractant() ? environment_->attractant_mM(at) : 0.0;
  const double temperature = environment_->thermal ? environment_->thermal->temperature_C(at) : 0.0;
  if (!adapted_) {  // no step change at the first sample
    attractant_adapted_mM_ = c;
    temperature_adapted_C_ = temperature;
    adapted_ = true;
  }
  // ASE and AFD adapt: each reports the change from a level that follows
  // the stimulus with a lag, i.e. its rate of change over about tau, the
  // temporal comparison behind the pirouette strategy and thermotaxis.
  level(senses_, neural::Sense::attractant_rise) = c - attractant_adapted_mM_;
  level(senses_, neural::Sense::attractant_fall) = attractant_adapted_mM_ - c;
  if (environment_->has_repellent()) level(senses_, neural::Sense::repellent) = environment_->repellent_mM(at);
  if (environment_->thermal) {
    // Away from the preferred temperature is positive: warming above it,
    // cooling below it.
    const double away = temperature >= environment_->thermal->preferred_C ? 1.0 : -1.0;
    level(senses_, neural::Sense::warmth) = away * (temperature - temperature_adapted_C_);
  }
  const double dt = settings_.physics_steps_per_neural_step * model_.params().dt;
  const double k = std::min(1.0, dt / encoder_.params().senses.adaptation_tau_s);
  attractant_adapted_mM_ += k * (c - attractant_adapted_mM_);
  temperature_adapted_C_ += k * (temperature - temperature_adapted_C_);
}

void ClosedLoop::advance() {
  sample_senses();
  encoder_.encode(state_, senses_, drive_);
  for (const auto& [n, mV] : impulses_) drive_[static_cast<std::size_t>(n)] += mV;
  if (settings_.noise_mV > 0.0)
    for (std::size_t i = 0; i < drive_.size(); ++i)
      drive_[i] += settings_.noise_mV * noise_sample(settings_.seed, static_cast<std::uint64_t>(steps_), i);
  impulses_.clear();
  for (int i = 0; i < backend_.neuron_count(); ++i) backend_.set_drive(i, drive_[static_cast<std::size_t>(i)]);
  backend_.step();
  // This interval runs on the previous step's theta; this step's applies next.
  applied_ = next_;
  for (int m = 0; m < anatomy::kMuscleCount && m < backend_.muscle_count(); ++m)
    next_[m] = settings_.muscle_gain * backend_.theta(m);
  for (int k = 0; k < settings_.physics_steps_per_neural_step; ++k) {
    state_.theta = applied_;
    stepper_.step(state_);
  }
  ++steps_;
}

}  // namespace lockworm::bridge
