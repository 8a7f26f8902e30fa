// A bit-level SPI master for the Verilator model of the board top
// (rtl/fpga/lw_ice40_top.sv), the link protocol of rtl/fpga/README.md on top
// of it, and a HostPort over that link, so that host code written against
// hls::HostPort runs unchanged over SPI.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hls/lw_host_port.hpp"

class VerilatedContext;
class Vlw_ice40_top;

namespace lockworm::fpga {

// The verilated board on a time axis in picoseconds: its system clock runs
// at 24 MHz (the PLL's clock), and the SPI pins change at any instant in
// between, as an asynchronous master's would. SCK clocks the slave's own
// domain, so every pin change is evaluated at once.
class Board {
 public:
  static constexpr int64_t kClockPs = 41'666;  // 24 MHz
  // rand_reset as Verilator's +verilator+rand+reset+N (0 zeros, 1 ones,
  // 2 random) for every bit the RTL does not reset.
  explicit Board(int rand_reset = 0, int seed = 1);
  ~Board();
  Board(const Board&) = delete;
  Board& operator=(const Board&) = delete;

  void advance(int64_t ps);  // runs the system clock's edges in the next ps
  void tick() { advance(kClockPs); }
  uint64_t cycles() const { return cycles_; }
  int64_t now_ps() const { return now_; }

  void set_pins(bool cs_n, bool sck, bool mosi);
  bool miso() const;
  bool done_pin() const;
  bool led_red_on() const;
  bool led_green_on() const;

 private:
  std::unique_ptr<VerilatedContext> context_;
  std::unique_ptr<Vlw_ice40_top> top_;
  uint64_t cycles_ = 0;
  int64_t now_ = 0;
  int64_t next_edge_ = kClockPs / 2;
  bool clk_ = false;
};

// A number of system clocks in picoseconds.
inline constexpr int64_t clocks_ps(double clocks) { return static_cast<int64_t>(clocks * Board::kClockPs); }

// Mode 0 timing in picoseconds. The slave needs each SCK half period to be
// at least 0.4 system clocks (SCK <= 1.25 clk, 30 MHz at 24 MHz); half
// periods are drawn from [half_min, half_max] to mimic a master whose clock
// is not locked to ours.
struct SpiTiming {
  int64_t half_min = 16'667;  // SCK at 30 MHz, the slave's limit at 24 MHz
  int64_t half_max = 16'667;
  int64_t cs_setup = clocks_ps(1);  // CS fall to the first SCK rise
  int64_t cs_hold = clocks_ps(1);   // last SCK fall to CS rise
  int64_t cs_idle = clocks_ps(8);   // CS high between transactions
  uint32_t seed = 1;
};

// A noisy line for the fault-injection tests: each bit driven on MOSI and
// each bit sampled from MISO is inverted with its own probability, from a
// seeded generator (the same seed gives the same flips).
struct BitFlips {
  double mosi_rate = 0.0;
  double miso_rate = 0.0;
  uint32_t seed = 1;
  // Also one MOSI bit in every transfer, anywhere but its last byte (a
  // write's ack slot), so that no write frame gets through intact.
  bool mosi_one_per_frame = false;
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
  // Holds CS high this many more system clocks.
  void idle(int clocks) { board_.advance(clocks_ps(clocks)); }

  void set_flips(const BitFlips& flips);
  uint64_t mosi_flips() const { return mosi_flips_; }
  uint64_t miso_flips() const { return miso_flips_; }

 private:
  int64_t half();
  bool flip(std::bernoulli_distribution& d);

  Board& board_;
  SpiTiming timing_;
  std::mt19937 rng_;
  uint64_t bits_ = 0;
  std::mt19937 flip_rng_;
  std::bernoulli_distribution mosi_flip_{0.0}, miso_flip_{0.0};
  bool one_per_frame_ = false;
  uint64_t mosi_flips_ = 0, miso_flips_ = 0;
};

// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, MSB first, no final xor),
// the link's frame check; "123456789" gives 0x29B1.
uint16_t crc16(std::span<const uint8_t> bytes, uint16_t crc = 0xFFFF);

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
inline constexpr uint8_t kCrcError = 0x04;   // the previous transaction failed its CRC (refused)
inline constexpr uint8_t kDone = 0x02;
inline constexpr uint8_t kBusy = 0x01;
}  // namespace status
namespace frame {
inline constexpr uint8_t kAckOk = 0x3C;   // a write's CRC (a read's header CRC) checked
inline constexpr uint8_t kAckBad = 0xC3;  // it did not: the frame is refused
inline constexpr int kMaxBurst = 64;      // words per write frame (the slave's buffer)
inline constexpr int kMaxRead = 128;      // words per read frame (the host's choice, README)
inline constexpr size_t kReadAck = 8;     // MISO index of a read's ack byte
inline constexpr size_t kReadData = 10;   // MISO index of its first data byte, after a pad byte
inline constexpr size_t kPollBytes = 4;   // no-op, then status, write counter, CRC
// CS high after a write frame of n words, in system clocks, while the slave
// closes the frame and replays the words into the engine.
inline constexpr int commit_clocks(int n) { return n + 12; }
}  // namespace frame

// The link stayed broken: the message names the transaction and how many
// times it was tried.
class LinkError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SpiLink {
 public:
  // A refused or corrupted frame is sent again, up to `max_attempts` times in
  // all; then LinkError.
  explicit SpiLink(SpiMaster& master, int max_attempts = 8) : master_(master), max_attempts_(max_attempts) {}

  uint8_t poll();  // a checked no-op: the status byte
  void write32(uint32_t addr, std::span<const uint32_t> words, bool fixed = false);
  void write16(uint32_t addr, std::span<const uint32_t> words, bool fixed = false);  // low halves
  std::vector<uint32_t> read32(uint32_t addr, int count, bool fixed = false);
  std::vector<uint32_t> read16(uint32_t addr, int count, bool fixed = false);
  // The list as bursts of consecutive addresses, 16-bit where every word fits.
  void write_all(const std::vector<std::pair<uint32_t, uint32_t>>& writes);

  uint8_t last_status() const { return status_; }  // from the last transaction
  SpiMaster& master() { return master_; }
  uint64_t retries() const { return retries_; }  // frames sent again
  uint8_t write_counter() const { return seq_.value_or(0); }  // the slave's, as last seen

  // Whole frames as the slave expects them, CRC and ack slot included; at
  // most kMaxBurst words for a write.
  static std::vector<uint8_t> write_frame(uint32_t addr, std::span<const uint32_t> words, bool half, bool fixed);
  static std::vector<uint8_t> read_frame(uint32_t addr, int count, bool half, bool fixed, int extra_words = 0);

 private:
  void write(uint32_t addr, std::span<const uint32_t> words, bool half, bool fixed);
  void write_burst(uint32_t addr, std::span<const uint32_t> words, bool half, bool fixed);
  std::vector<uint32_t> read(uint32_t addr, int count, bool half, bool fixed);
  SpiMaster& master_;
  int max_attempts_;
  uint8_t status_ = 0;
  std::optional<uint8_t> seq_;  // the slave's count of applied writes
  uint64_t retries_ = 0;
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
