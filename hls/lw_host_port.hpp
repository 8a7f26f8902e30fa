// The engine's host port as seen from software: the interface every neural
// engine implementation offers (the Verilator model of the RTL, and the HLS
// kernel behind a C++ model of the same register map), the cycle formula,
// and the list of writes that configures an engine. Host-side code, not part
// of the synthesisable kernel.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hls/lw_engine.hpp"

namespace lockworm::hls {

class HostPort {
 public:
  virtual ~HostPort() = default;
  virtual void write(uint32_t addr, uint32_t data) = 0;
  virtual uint32_t read(uint32_t addr) = 0;
  // Reads out.size() consecutive words from `first`: the same bus reads as
  // one read() each, which an implementation may issue back to back.
  virtual void read_block(uint32_t first, std::span<uint32_t> out) {
    for (std::size_t k = 0; k < out.size(); ++k) out[k] = read(first + static_cast<uint32_t>(k));
  }
  // Pulses start and returns once done rises; the result is the number of
  // cycles the engine was busy (for the HLS model: the documented formula).
  // Throws EngineHangError if done does not rise within the cycle budget.
  virtual uint32_t step() = 0;
  // Fault injection for the timing tests: the next step starts with
  // CTRL.hang set, so the engine never raises done.
  void arm_hang_fault() { hang_armed_ = true; }

 protected:
  bool take_hang_fault() { return std::exchange(hang_armed_, false); }

 private:
  bool hang_armed_ = false;
};

// Thrown when an engine does not finish a step within its cycle budget.
struct EngineHangError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Entries one step visits: the pointer walk over the row ends.
int entries_visited(const EngineConfig& config);

// Busy cycles of one step: the entries of each row in pairs, one pair per
// cycle, and one cycle per neuron and per muscle for its row-end marker,
// which an odd row's last entry shares (a row of E_n entries takes
// floor(E_n / 2) + 1 cycles; the finish overlaps the next row), and
// kStepOverheadCycles for the row-end prefetches and the pipelines' drains
// (docs/neural-engine.md derives it cycle by cycle).
inline constexpr uint32_t kStepOverheadCycles = 24;
uint32_t step_cycles(const EngineConfig& config);
// The most cycles a step of this many neurons, muscles and entries visited
// can take (every row of even length): the RTL host's hang budget.
uint32_t step_cycles_at_most(int neurons, int muscles, int entries);

// "V Q7.8 / K Q1.14": the formats as messages name them.
std::string format_name(const Formats& formats);

// Every host write that loads `config` and the state `state`, in address
// order: registers, then each memory region. Each V or K word is sent as its
// low VWidth / KWidth bits (the V region: the latch at bit VWidth).
std::vector<std::pair<uint32_t, uint32_t>> configuration_writes(const Formats& formats, const EngineConfig& config,
                                                                const EngineState& state);
void load(HostPort& port, const Formats& formats, const EngineConfig& config, const EngineState& state);
inline std::vector<std::pair<uint32_t, uint32_t>> configuration_writes(const EngineConfig& config,
                                                                       const EngineState& state) {
  return configuration_writes(kDefaultFormats, config, state);
}
inline void load(HostPort& port, const EngineConfig& config, const EngineState& state) {
  load(port, kDefaultFormats, config, state);
}

// The HLS kernel behind the register map, with the RTL's access rules:
// out-of-range offsets are ignored (writes) or read as 0, and set the
// sticky access-error bit. At the given formats (std::invalid_argument
// outside the allowed range), with the RTL's field widths: a V or K word
// keeps its low VWidth / KWidth bits and reads back zero-extended.
class HlsHostPort final : public HostPort {
 public:
  explicit HlsHostPort(const Formats& formats = kDefaultFormats);
  void write(uint32_t addr, uint32_t data) override;
  uint32_t read(uint32_t addr) override;
  uint32_t step() override;

  const EngineConfig& config() const { return *config_; }
  const EngineState& state() const { return *state_; }
  const Formats& formats() const { return formats_; }

 private:
  Formats formats_;
  std::unique_ptr<EngineConfig> config_;
  std::unique_ptr<EngineState> state_;
  bool done_ = false;
  bool error_ = false;
  uint32_t cycles_ = 0;
  // Whether cycles_ is step_cycles() of the configuration as it is: only the
  // counts and row ends move it, and walking the rows every step cost about
  // 1 % of a connectome step.
  bool cycles_known_ = false;
  uint32_t steps_ = 0;
};

}  // namespace lockworm::hls
