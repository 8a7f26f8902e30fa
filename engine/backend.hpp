// The three neural backends behind one interface, as the lockstep scheduler
// sees them: set each neuron's external drive, run one neural step, read
// potentials, latches and muscle activations.
//  - rtl:   the Verilator model of rtl/lw_engine.sv through its host port
//  - hls:   the HLS kernel behind the same register map (bit-exact with rtl)
//  - float: the same equations in double precision, the reference for the
//           fixed-point backends' quantisation error
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "neural/network.hpp"
#include "hls/lw_host_port.hpp"

namespace lockworm::engine {

// Everything a backend's next step depends on besides its configuration,
// as plain numbers each backend packs in its own order: what a checkpoint
// saves and a resumed run restores.
struct EngineSnapshot {
  std::string backend;
  std::vector<double> reals;
  std::vector<std::int64_t> integers;
};

// The float backend's forward Euler step ran away: a potential became
// non-finite or left +-(kDivergedMV + 10 |drive|) (the fixed-point engines
// saturate instead, and count it).
class NeuralDivergenceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
inline constexpr double kDivergedMV = 1e4;

class NeuralBackend {
 public:
  virtual ~NeuralBackend() = default;
  virtual std::string name() const = 0;
  virtual int neuron_count() const = 0;
  virtual int muscle_count() const = 0;

  // External drive of a neuron for the coming steps, as the depolarisation
  // I/gL it causes (mV). It stays until changed. A drive beyond the
  // backend's range saturates, and saturations() counts it.
  virtual void set_drive(int neuron, double mV) = 0;
  // One neural step.
  virtual void step() = 0;
  virtual double potential_mV(int neuron) const = 0;
  virtual bool latched(int neuron) const = 0;  // bistable latch (false for graded)
  virtual double theta(int muscle) const = 0;  // 0 .. theta_max

  // Engine clock cycles of the last step (the rtl backend counts them; the
  // hls backend reports the formula; float has none: 0).
  virtual uint32_t last_step_cycles() const = 0;
  virtual int64_t saturations() const = 0;

  // The dynamic state, and its restoration into a backend built from the
  // same network and dt. restore() throws std::invalid_argument for a
  // snapshot of another backend or another network size.
  virtual EngineSnapshot snapshot() const = 0;
  virtual void restore(const EngineSnapshot& snapshot) = 0;
  // The host port of a fixed-point engine (fault injection, tracing), or
  // nullptr for the float backend, which has none.
  virtual hls::HostPort* host_port() { return nullptr; }
};

// A fixed-point engine (rtl or hls) behind its host port: the compiled image
// is loaded through the port as a real FPGA would be configured. `formats`
// must be those the port's engine is built at (the network is compiled to
// them, and the words read back are decoded with them).
class FixedPointBackend final : public NeuralBackend {
 public:
  FixedPointBackend(std::string name, std::unique_ptr<hls::HostPort> port, const neural::Network& network, double dt_s,
                    const hls::Formats& formats = hls::kDefaultFormats);
  std::string name() const override { return name_; }
  int neuron_count() const override { return neurons_; }
  int muscle_count() const override { return muscles_; }
  void set_drive(int neuron, double mV) override;
  void step() override;
  double potential_mV(int neuron) const override;
  bool latched(int neuron) const override;
  double theta(int muscle) const override;
  uint32_t last_step_cycles() const override { return cycles_; }
  int64_t saturations() const override { return saturations_; }
  // The engine's state is read back and written through the host port, as
  // a host would save and reload a real FPGA: V and latch, theta, I_ext.
  EngineSnapshot snapshot() const override;
  void restore(const EngineSnapshot& snapshot) override;

  hls::HostPort& port() { return *port_; }
  hls::HostPort* host_port() override { return port_.get(); }
  const hls::Formats& formats() const { return formats_; }

 private:
  std::string name_;
  hls::Formats formats_;
  double v_scale_;  // 2^v_frac: a V word per mV
  std::unique_ptr<hls::HostPort> port_;
  int neurons_ = 0;
  int muscles_ = 0;
  std::vector<int32_t> drive_;       // V words last written
  // V and latch words of the last step, read on demand (v_words()).
  const std::vector<uint32_t>& v_words() const;
  mutable std::vector<uint32_t> v_words_;
  mutable bool v_read_ = true;  // v_words_ holds the engine's V
  std::vector<int32_t> theta_words_;  // sign-extended
  std::vector<uint32_t> theta_raw_;   // as read: the low KWidth bits
  uint32_t cycles_ = 0;
  int64_t saturations_ = 0;
};

// The same model in double precision (engine/float_backend.cpp).
std::unique_ptr<NeuralBackend> make_float_backend(const neural::Network& network, double dt_s);

}  // namespace lockworm::engine
