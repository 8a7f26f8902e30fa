#include "bridge/neural_backend.hpp"

#include <cmath>

namespace lockworm::neural {
namespace {

constexpr int32_t kVMaxWord = (1 << (hls::kVWidth - 1)) - 1;
constexpr int32_t kVMinWord = -(1 << (hls::kVWidth - 1));

}  // namespace

FixedPointBackend::FixedPointBackend(std::string name, std::unique_ptr<hls::HostPort> port, const Network& network,
                                     double dt_s)
    : name_(std::move(name)), port_(std::move(port)) {
  const CompiledNetwork image = compile(network, dt_s);
  neurons_ = image.config->n_neurons;
  muscles_ = image.config->n_muscles;
  hls::load(*port_, *image.config, *image.state);
  drive_.assign(static_cast<std::size_t>(neurons_), 0);
  v_words_.resize(static_cast<std::size_t>(neurons_));
  for (int i = 0; i < neurons_; ++i)
    v_words_[static_cast<std::size_t>(i)] =
        static_cast<uint16_t>(image.state->v[i]) | (uint32_t{image.state->on[i]} << 16);
  theta_words_.assign(static_cast<std::size_t>(muscles_), 0);
}

void FixedPointBackend::set_drive(int neuron, double mV) {
  const double scaled = std::round(mV * double(1 << hls::kVFrac));
  int32_t word = 0;
  if (!(scaled <= kVMaxWord)) {  // also catches NaN: saturate high, count it
    word = kVMaxWord;
    ++saturations_;
  } else if (scaled < kVMinWord) {
    word = kVMinWord;
    ++saturations_;
  } else {
    word = static_cast<int32_t>(scaled);
  }
  int32_t& last = drive_.at(static_cast<std::size_t>(neuron));
  if (word == last) return;  // the engine keeps inputs between steps
  last = word;
  port_->write(hls::address(hls::kRegionIExt, static_cast<uint32_t>(neuron)), static_cast<uint16_t>(word));
}

void FixedPointBackend::step() {
  cycles_ = port_->step();
  for (int i = 0; i < neurons_; ++i)
    v_words_[static_cast<std::size_t>(i)] = port_->read(hls::address(hls::kRegionV, static_cast<uint32_t>(i)));
  for (int m = 0; m < muscles_; ++m)
    theta_words_[static_cast<std::size_t>(m)] =
        static_cast<int16_t>(port_->read(hls::address(hls::kRegionTheta, static_cast<uint32_t>(m))));
}

double FixedPointBackend::potential_mV(int neuron) const {
  return from_v(static_cast<int16_t>(v_words_.at(static_cast<std::size_t>(neuron)) & 0xFFFFu));
}

bool FixedPointBackend::latched(int neuron) const {
  return (v_words_.at(static_cast<std::size_t>(neuron)) >> 16) & 1u;
}

double FixedPointBackend::theta(int muscle) const { return from_k(theta_words_.at(static_cast<std::size_t>(muscle))); }

}  // namespace lockworm::neural
