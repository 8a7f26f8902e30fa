#include "engine/backend.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace lockworm::engine {

// The backends run the networks of neural/: its vocabulary is theirs.
using namespace neural;
namespace {

uint32_t v_bits(const hls::Formats& f, int32_t v) { return hls::low_bits(static_cast<uint32_t>(v), f.v_width()); }

}  // namespace

FixedPointBackend::FixedPointBackend(std::string name, std::unique_ptr<hls::HostPort> port, const Network& network,
                                     double dt_s, const hls::Formats& formats)
    : name_(std::move(name)), formats_(formats), v_scale_(std::ldexp(1.0, formats.v_frac)), port_(std::move(port)) {
  const CompiledNetwork image = compile(network, dt_s, formats_);
  neurons_ = image.config->n_neurons;
  muscles_ = image.config->n_muscles;
  hls::load(*port_, formats_, *image.config, *image.state);
  drive_.assign(static_cast<std::size_t>(neurons_), 0);
  v_words_.resize(static_cast<std::size_t>(neurons_));
  for (int i = 0; i < neurons_; ++i)
    v_words_[static_cast<std::size_t>(i)] =
        v_bits(formats_, image.state->v[i]) | (uint32_t{image.state->on[i]} << formats_.v_width());
  theta_words_.assign(static_cast<std::size_t>(muscles_), 0);
  theta_raw_.assign(static_cast<std::size_t>(muscles_), 0);
}

void FixedPointBackend::set_drive(int neuron, double mV) {
  const int32_t v_max_word = (int32_t{1} << (formats_.v_width() - 1)) - 1;
  const int32_t v_min_word = -(int32_t{1} << (formats_.v_width() - 1));
  // mV times 2^v_frac: a product with a power of two is exact, as ldexp is,
  // and the same value, without ldexp's library call for every neuron
  // every step.
  const double scaled = std::round(mV * v_scale_);
  int32_t word = 0;
  if (!(scaled <= v_max_word)) {  // also catches NaN: saturate high, count it
    word = v_max_word;
    ++saturations_;
  } else if (scaled < v_min_word) {
    word = v_min_word;
    ++saturations_;
  } else {
    word = static_cast<int32_t>(scaled);
  }
  int32_t& last = drive_.at(static_cast<std::size_t>(neuron));
  if (word == last) return;  // the engine keeps inputs between steps
  last = word;
  port_->write(hls::address(hls::kRegionIExt, static_cast<uint32_t>(neuron)), v_bits(formats_, word));
}

// The closed loop needs theta alone, so a step reads back theta; V is read
// when it is first asked for after the step (the FPGA link's closed-loop
// step reads theta only, rtl/fpga/README.md). Nothing writes V between
// steps, so a later read gives the same words.
void FixedPointBackend::step() {
  cycles_ = port_->step();
  v_read_ = false;
  port_->read_block(hls::address(hls::kRegionTheta, 0), theta_raw_);
  for (std::size_t m = 0; m < theta_raw_.size(); ++m)
    theta_words_[m] = hls::sign_extend(theta_raw_[m], formats_.k_width());
}

const std::vector<uint32_t>& FixedPointBackend::v_words() const {
  if (!v_read_) {
    port_->read_block(hls::address(hls::kRegionV, 0), v_words_);
    v_read_ = true;
  }
  return v_words_;
}

double FixedPointBackend::potential_mV(int neuron) const {
  return from_v(hls::sign_extend(v_words().at(static_cast<std::size_t>(neuron)), formats_.v_width()), formats_);
}

bool FixedPointBackend::latched(int neuron) const {
  return (v_words().at(static_cast<std::size_t>(neuron)) >> formats_.v_width()) & 1u;
}

EngineSnapshot FixedPointBackend::snapshot() const {
  // The words read back after the last step and the drive last written are
  // exactly what the engine holds (the host port is the only writer), so
  // saving needs no bus traffic beyond V's read-back, if nothing has asked
  // for V since the step.
  EngineSnapshot s{name_, {}, {}};
  s.integers.reserve(v_words_.size() + theta_words_.size() + drive_.size() + 2);
  s.integers.push_back(cycles_);
  s.integers.push_back(saturations_);
  for (uint32_t w : v_words()) s.integers.push_back(w);
  for (int32_t w : theta_words_) s.integers.push_back(w);
  for (int32_t w : drive_) s.integers.push_back(w);
  return s;
}

void FixedPointBackend::restore(const EngineSnapshot& s) {
  const std::size_t want = 2 + v_words_.size() + theta_words_.size() + drive_.size();
  if (s.backend != name_ || s.integers.size() != want || !s.reals.empty())
    throw std::invalid_argument("restore: the snapshot is of a " + s.backend + " engine with " +
                                std::to_string(s.integers.size()) + " words; this " + name_ + " engine needs " +
                                std::to_string(want));
  std::size_t k = 0;
  cycles_ = static_cast<uint32_t>(s.integers[k++]);
  saturations_ = s.integers[k++];
  for (std::size_t i = 0; i < v_words_.size(); ++i) {
    v_words_[i] = static_cast<uint32_t>(s.integers[k++]);
    port_->write(hls::address(hls::kRegionV, static_cast<uint32_t>(i)), v_words_[i]);
  }
  v_read_ = true;
  for (std::size_t m = 0; m < theta_words_.size(); ++m) {
    theta_words_[m] = static_cast<int32_t>(s.integers[k++]);
    port_->write(hls::address(hls::kRegionTheta, static_cast<uint32_t>(m)),
                 hls::low_bits(static_cast<uint32_t>(theta_words_[m]), formats_.k_width()));
  }
  for (std::size_t i = 0; i < drive_.size(); ++i) {
    drive_[i] = static_cast<int32_t>(s.integers[k++]);
    port_->write(hls::address(hls::kRegionIExt, static_cast<uint32_t>(i)), v_bits(formats_, drive_[i]));
  }
}

double FixedPointBackend::theta(int muscle) const {
  return from_k(theta_words_.at(static_cast<std::size_t>(muscle)), formats_);
}

}  // namespace lockworm::engine
