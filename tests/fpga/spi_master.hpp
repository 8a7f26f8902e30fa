// A bit-level SPI master for the Verilator model of the board top
// (rtl/fpga/lw_ice40_top.sv), the link protocol of rtl/fpga/README.md on top
// of it, and a HostPort over that link, so that host code written against
// hls::HostPort runs unchanged over SPI.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <span>
#include <utility>
#include <vector>

#include "hls/lw_host_port.hpp"

class VerilatedContext;
class Vlw_ice40_top;

namespace lockworm::fpga {

// The verilated board, clocked one system clock at a time. The SPI pins are
// inputs set between clocks, as an asynchronous master's would be sampled.
class Board {
 public:
  // rand_reset as Verilator's +verilator+rand+reset+N (0 zeros, 1 ones,
  // 2 random) for every bit the RTL does not reset.
  explicit Board(int rand_reset = 0, int seed = 1);
  ~Board();
  Board(const Board&) = delete;
  Board& operator=(const Board&) = delete;

  void tick();
  uint64_t cycles() const { return cycles_; }

  void set_pins(bool cs_n, bool sck, bool mosi);
  bool miso() const;
  bool done_pin() const;
  bool led_red_on() const;
  bool led_green_on() const;

 private:
  std::unique_ptr<VerilatedContext> context_;
  std::unique_ptr<Vlw_ice40_top> top_;
  uint64_t cycles_ = 0;
};

// Mode 0 timing in system clocks. The slave needs each SCK half period to be
// at least 2 clocks (SCK <= clk/4); half periods are drawn from
// [half_min, half_max] to mimic a master whose clock is not locked to ours.
struct SpiTiming {
  int half_min = 2;
  int half_max = 2;
  int cs_setup = 2;  // CS fall to the first SCK rise
  int cs_hold = 2;   // last SCK fall to CS rise
  int cs_idle = 2;   // CS high between transactions
  uint32_t seed = 1;
};

class SpiMaster {
 public:
  explicit SpiMaster(Board& board, const SpiTiming& timing = {});
  // One transaction: CS low, every byte out on MOSI MSB first, CS high.
  // Returns the bytes seen on MISO, sampled at each SCK rise.
  std::vector<uint8_t> transfer(std::span<const uint8_t> mosi);
  // Transfers only `bits` bits of `mosi` (to cut a transaction short).
  std::vector<uint8_t> transfer_bits(std::span<const uint8_t> mosi, size_t bits);
  uint64_t bits_sent() const { return bits_; }

 private:
  void wait(int clocks);
  int half();

  Board& board_;
  SpiTiming timing_;
  std::mt19937 rng_;
  uint64_t bits_ = 0;
};

// The link protocol (rtl/fpga/README.md).
namespace cmd {
inline constexpr uint8_t kNop = 0x00;
inline constexpr uint8_t kValid = 0x80;
inline constexpr uint8_t kRead = 0x40;
inline constexpr uint8_t kFixed = 0x02;
inline constexpr uint8_t kHalf = 0x01;
}  // namespace cmd
namespace status {
inline constexpr uint8_t kTagMask = 0xF0;
inline constexpr uint8_t kTag = 0xA0;
inline constexpr uint8_t kLinkError = 0x08;  // the previous transaction was malformed
inline constexpr uint8_t kDone = 0x02;
inline constexpr uint8_t kBusy = 0x01;
}  // namespace status

class SpiLink {
 public:
  explicit SpiLink(SpiMaster& master) : master_(master) {}

  uint8_t poll();  // a one-byte no-op: just the status byte
  void write32(uint32_t addr, std::span<const uint32_t> words, bool fixed = false);
  void write16(uint32_t addr, std::span<const uint32_t> words, bool fixed = false);  // low halves
  std::vector<uint32_t> read32(uint32_t addr, int count, bool fixed = false);
  std::vector<uint32_t> read16(uint32_t addr, int count, bool fixed = false);
  // The list as bursts of consecutive addresses, 16-bit where every word fits.
  void write_all(const std::vector<std::pair<uint32_t, uint32_t>>& writes);

  uint8_t last_status() const { return status_; }  // from the last transaction
  SpiMaster& master() { return master_; }

  static std::vector<uint8_t> write_frame(uint32_t addr, std::span<const uint32_t> words, bool half, bool fixed);
  static std::vector<uint8_t> read_frame(uint32_t addr, int count, bool half, bool fixed, int extra_words = 0);

 private:
  std::vector<uint32_t> read(uint32_t addr, int count, bool half, bool fixed);
  SpiMaster& master_;
  uint8_t status_ = 0;
};

// hls::HostPort over the link: single-word transactions, and a step that
// writes CTRL and polls the status byte until done.
class SpiHostPort final : public hls::HostPort {
 public:
  explicit SpiHostPort(SpiLink& link, uint64_t poll_budget = 1u << 20) : link_(link), budget_(poll_budget) {}
  void write(uint32_t addr, uint32_t data) override;
  uint32_t read(uint32_t addr) override;
  uint32_t step() override;  // the engine's CYCLES register after the step
  uint64_t polls() const { return polls_; }

 private:
  SpiLink& link_;
  uint64_t budget_;
  uint64_t polls_ = 0;
};

}  // namespace lockworm::fpga
