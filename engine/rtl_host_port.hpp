// The RTL neural engine (the Verilator model of rtl/lw_engine.sv) behind the
// same HostPort interface as the HLS kernel: every access is a real bus
// cycle on the model's host port, and step() clocks it until done rises.
// Verilator fixes the formats when it builds a model, so there is one model
// per formats built (bridge/CMakeLists.txt): the defaults, V Q7.8 / K Q1.14,
// which the rtl backend and the FPGA use, and V Q7.6 / K Q1.10 for the
// RTL-vs-HLS check away from the defaults.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "hls/lw_host_port.hpp"

class VerilatedContext;
class VerilatedFstC;

namespace lockworm::engine {

class RtlModel;  // one verilated lw_engine, whichever formats it was built at

// The host port's input pins, held between transactions.
struct RtlPins {
  uint8_t rst_n = 0;
  uint8_t req = 0;
  uint8_t we = 0;
  uint32_t addr = 0;
  uint32_t wdata = 0;
};

struct RtlOptions {
  // Verilator's +verilator+rand+reset+N: 0 = zeros, 1 = ones, 2 = random
  // initial values for every register and memory bit the RTL does not reset.
  int rand_reset = 0;
  int seed = 1;
  std::string trace_fst;   // empty: no waveform
  bool tracing = true;     // the initial set_tracing() state
  // Cycles step() waits for done before it gives up; 0 = the worst case the
  // cycle formula allows at full capacity.
  uint64_t cycle_budget = 0;
};

class RtlHostPort final : public hls::HostPort {
 public:
  // std::invalid_argument when no model was built at `formats`.
  explicit RtlHostPort(const RtlOptions& options = {}, const hls::Formats& formats = hls::kDefaultFormats);
  // The formats a Verilator model exists for, the defaults first.
  static std::vector<hls::Formats> built_formats();
  ~RtlHostPort() override;
  RtlHostPort(const RtlHostPort&) = delete;
  RtlHostPort& operator=(const RtlHostPort&) = delete;

  void write(uint32_t addr, uint32_t data) override;
  uint32_t read(uint32_t addr) override;
  void read_block(uint32_t first, std::span<uint32_t> out) override;
  uint32_t step() override;

  uint64_t cycles() const { return cycles_; }  // clock cycles simulated since construction
  // With a trace file open: whether cycles are written to it (a window keeps
  // files small).
  void set_tracing(bool on) { tracing_ = on; }
  uint64_t steps() const { return steps_; }
  const hls::Formats& formats() const { return formats_; }

 private:
  void tick();

  std::unique_ptr<VerilatedContext> context_;
  hls::Formats formats_;
  std::unique_ptr<RtlModel> top_;
  std::unique_ptr<VerilatedFstC> trace_;
  uint64_t cycles_ = 0;
  uint64_t steps_ = 0;
  uint64_t budget_ = 0;
  bool tracing_ = true;
  RtlPins pins_;
};

}  // namespace lockworm::engine
