#include "tests/fpga/spi_master.hpp"

#include <verilated.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "Vlw_ice40_top.h"

namespace lockworm::fpga {

namespace {
// Longer than the top's power-on reset (2^PorBits clocks plus the
// synchronisers) at its default PorBits.
constexpr int kResetClocks = 256;
}  // namespace

Board::Board(int rand_reset, int seed) : context_(std::make_unique<VerilatedContext>()) {
  context_->randReset(rand_reset);
  context_->randSeed(seed);
  top_ = std::make_unique<Vlw_ice40_top>(context_.get(), "lw_ice40_top");
  top_->clk_i = 0;
  top_->btn_ni = 1;
  // CS starts low and rises during reset: on the chip CS high clears the
  // slave's SCK-domain state as a level, but a simulated clear acts only on
  // its edge.
  set_pins(false, false, false);
  tick();
  set_pins(true, false, false);
  for (int i = 0; i < kResetClocks; ++i) tick();
}

Board::~Board() { top_->final(); }

void Board::advance(int64_t ps) {
  const int64_t end = now_ + ps;
  while (next_edge_ <= end) {
    now_ = next_edge_;
    clk_ = !clk_;
    top_->clk_i = clk_;
    top_->eval();
    if (clk_) ++cycles_;
    next_edge_ += clk_ ? kClockPs / 2 : kClockPs - kClockPs / 2;
  }
  now_ = end;
}

void Board::set_pins(bool cs_n, bool sck, bool mosi) {
  top_->spi_cs_ni = cs_n;
  top_->spi_sck_i = sck;
  top_->spi_mosi_i = mosi;
  top_->eval();
}

bool Board::miso() const { return top_->spi_miso_o != 0; }
bool Board::done_pin() const { return top_->done_o != 0; }
bool Board::led_red_on() const { return top_->led_red_no == 0; }
bool Board::led_green_on() const { return top_->led_green_no == 0; }

SpiMaster::SpiMaster(Board& board, const SpiTiming& timing)
    : board_(board), timing_(timing), rng_(timing.seed), flip_rng_(1) {
  // The slave's limits (rtl/fpga/README.md): SCK at most 1.25 clk, CS set up
  // a clock before SCK, and high 8 clocks between frames.
  if (timing.half_min < SpiTiming{}.half_min || timing.half_max < timing.half_min)
    throw std::invalid_argument("SpiTiming: need 16667 ps <= half_min <= half_max (SCK at most 1.25 clk)");
  if (timing.cs_setup < clocks_ps(1) || timing.cs_hold < 0 || timing.cs_idle < clocks_ps(8))
    throw std::invalid_argument("SpiTiming: need cs_setup >= 1 clock, cs_hold >= 0 and cs_idle >= 8 clocks");
}

int64_t SpiMaster::half() {
  if (timing_.half_max == timing_.half_min) return timing_.half_min;
  return std::uniform_int_distribution<int64_t>(timing_.half_min, timing_.half_max)(rng_);
}

void SpiMaster::set_flips(const BitFlips& flips) {
  if (!(flips.mosi_rate >= 0.0 && flips.mosi_rate <= 1.0 && flips.miso_rate >= 0.0 && flips.miso_rate <= 1.0))
    throw std::invalid_argument("BitFlips: rates must lie in [0, 1]");
  flip_rng_.seed(flips.seed);
  mosi_flip_ = std::bernoulli_distribution(flips.mosi_rate);
  miso_flip_ = std::bernoulli_distribution(flips.miso_rate);
  one_per_frame_ = flips.mosi_one_per_frame;
}

bool SpiMaster::flip(std::bernoulli_distribution& d) { return d.p() > 0.0 && d(flip_rng_); }

std::vector<uint8_t> SpiMaster::transfer(std::span<const uint8_t> mosi) {
  return transfer_bits(mosi, mosi.size() * 8);
}

std::vector<uint8_t> SpiMaster::transfer_bits(std::span<const uint8_t> mosi, size_t bits) {
  // The line's errors are drawn once per bit, MOSI before MISO, so a seed
  // gives the same flips whatever the timing.
  std::vector<bool> out(bits), in_flip(bits);
  for (size_t i = 0; i < bits; ++i) {
    const bool b = ((mosi[i / 8] >> (7 - i % 8)) & 1u) != 0;
    const bool f = flip(mosi_flip_);
    mosi_flips_ += f;
    out[i] = b != f;
    in_flip[i] = flip(miso_flip_);
    miso_flips_ += in_flip[i];
  }
  if (one_per_frame_ && bits > 8) {
    const size_t i = std::uniform_int_distribution<size_t>(0, (bits - 1) / 8 * 8 - 1)(flip_rng_);
    out[i] = !out[i];
    ++mosi_flips_;
  }
  const auto bit_of = [&](size_t i) { return static_cast<bool>(out[i]); };
  std::vector<uint8_t> miso((bits + 7) / 8, 0);
  board_.set_pins(false, false, bits > 0 && bit_of(0));
  board_.advance(timing_.cs_setup);
  for (size_t i = 0; i < bits; ++i) {
    if (i > 0) {
      // Mode 0: MOSI changes with the falling edge, half a period before the
      // rise that samples it.
      board_.set_pins(false, false, bit_of(i));
      board_.advance(half());
    }
    // MISO as it stood before the rise (the slave moves it on the fall).
    if (board_.miso() != in_flip[i]) miso[i / 8] |= static_cast<uint8_t>(0x80u >> (i % 8));
    board_.set_pins(false, true, bit_of(i));
    board_.advance(half());
  }
  board_.set_pins(false, false, false);
  board_.advance(timing_.cs_hold);
  board_.set_pins(true, false, false);
  board_.advance(timing_.cs_idle);
  bits_ += bits;
  return miso;
}

uint16_t crc16(std::span<const uint8_t> bytes, uint16_t crc) {
  for (uint8_t byte : bytes) {
    crc = static_cast<uint16_t>(crc ^ (uint16_t{byte} << 8));
    for (int k = 0; k < 8; ++k) crc = static_cast<uint16_t>((crc & 0x8000u) ? (crc << 1) ^ 0x1021u : crc << 1);
  }
  return crc;
}

namespace {
void put_header(std::vector<uint8_t>& f, uint8_t command, uint32_t addr, int count) {
  f.push_back(command);
  f.push_back(static_cast<uint8_t>(addr >> 16));
  f.push_back(static_cast<uint8_t>(addr >> 8));
  f.push_back(static_cast<uint8_t>(addr));
  f.push_back(static_cast<uint8_t>(count >> 8));
  f.push_back(static_cast<uint8_t>(count));
}
void put_crc(std::vector<uint8_t>& f) {
  const uint16_t c = crc16(f);
  f.push_back(static_cast<uint8_t>(c >> 8));
  f.push_back(static_cast<uint8_t>(c));
}
uint16_t be16(const std::vector<uint8_t>& b, size_t i) { return static_cast<uint16_t>((b[i] << 8) | b[i + 1]); }
uint8_t command(bool read, bool half, bool fixed) {
  return static_cast<uint8_t>(cmd::kValid | (read ? cmd::kRead : 0) | (fixed ? cmd::kFixed : 0) |
                              (half ? cmd::kHalf : 0));
}
std::string hex(uint32_t v, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", digits, v);
  return buf;
}
std::string describe(const char* what, uint32_t addr, size_t words, bool half, bool fixed) {
  return std::string("SPI link: ") + what + (half ? "16" : "32") + " of " + std::to_string(words) + " word" +
         (words == 1 ? "" : "s") + (fixed ? " at fixed address " : " at address ") + hex(addr, 6);
}
}  // namespace

std::vector<uint8_t> SpiLink::write_frame(uint32_t addr, std::span<const uint32_t> words, bool half, bool fixed) {
  std::vector<uint8_t> f;
  put_header(f, command(false, half, fixed), addr, static_cast<int>(words.size()));
  for (uint32_t w : words) {
    if (!half) {
      f.push_back(static_cast<uint8_t>(w >> 24));
      f.push_back(static_cast<uint8_t>(w >> 16));
    }
    f.push_back(static_cast<uint8_t>(w >> 8));
    f.push_back(static_cast<uint8_t>(w));
  }
  put_crc(f);
  f.push_back(0);  // the slave's ack goes out on MISO
  return f;
}

std::vector<uint8_t> SpiLink::read_frame(uint32_t addr, int count, bool half, bool fixed, int extra_words) {
  std::vector<uint8_t> f;
  put_header(f, command(true, half, fixed), addr, count);
  put_crc(f);
  f.push_back(0);  // the ack on MISO
  f.push_back(0);  // a pad byte while the slave fetches the first word
  f.resize(f.size() + static_cast<size_t>(count + extra_words) * (half ? 2 : 4) + 2, 0);
  return f;
}

uint8_t SpiLink::poll() {
  const std::vector<uint8_t> nop(frame::kPollBytes, cmd::kNop);
  for (int attempt = 1;; ++attempt) {
    const auto miso = master_.transfer(nop);
    if ((miso[0] & status::kTagMask) == status::kTag && crc16(std::span(miso).first(2)) == be16(miso, 2)) {
      status_ = miso[0];
      seq_ = miso[1];
      return status_;
    }
    if (attempt == max_attempts_)
      throw LinkError("SPI link: no-op (status poll) corrupted on all " + std::to_string(attempt) +
                      " attempts (last reply " + hex(miso[0], 2) + " " + hex(miso[1], 2) + ", CRC " +
                      hex(be16(miso, 2), 4) + ")");
    ++retries_;
  }
}

// The slave counts the write frames it applies (the second byte of a
// no-op's reply). When a write's ack is lost on MISO, that count says
// whether the write went in, so a write is never applied twice (writing
// CTRL twice would start two steps).
void SpiLink::write_burst(uint32_t addr, std::span<const uint32_t> words, bool half, bool fixed) {
  const auto f = write_frame(addr, words, half, fixed);
  if (!seq_) poll();
  std::string last;
  for (int attempt = 1; attempt <= max_attempts_; ++attempt) {
    if (attempt > 1) ++retries_;
    const uint8_t before = *seq_;
    const auto miso = master_.transfer(f);
    master_.idle(frame::commit_clocks(static_cast<int>(words.size())));
    status_ = miso[0];
    const uint8_t ack = miso.back();
    if (ack == frame::kAckOk) {
      seq_ = static_cast<uint8_t>(before + 1);
      return;
    }
    if (ack == frame::kAckBad) {
      last = "refused (CRC)";
      continue;
    }
    try {
      poll();
    } catch (const LinkError& e) {
      throw LinkError(describe("write", addr, words.size(), half, fixed) + ": attempt " + std::to_string(attempt) +
                      " of " + std::to_string(max_attempts_) + " lost its ack, and then " + e.what());
    }
    if (*seq_ == static_cast<uint8_t>(before + 1)) return;
    if (*seq_ != before)
      throw LinkError(describe("write", addr, words.size(), half, fixed) + ": the slave's write counter went from " +
                      std::to_string(before) + " to " + std::to_string(*seq_));
    last = "ack lost (" + hex(ack, 2) + "), not applied";
  }
  throw LinkError(describe("write", addr, words.size(), half, fixed) + " failed on all " +
                  std::to_string(max_attempts_) + " attempts (last: " + last + ")");
}

void SpiLink::write(uint32_t addr, std::span<const uint32_t> words, bool half, bool fixed) {
  for (size_t i = 0; i < words.size(); i += frame::kMaxBurst) {
    const size_t n = std::min(words.size() - i, static_cast<size_t>(frame::kMaxBurst));
    write_burst(fixed ? addr : addr + static_cast<uint32_t>(i), words.subspan(i, n), half, fixed);
  }
}

void SpiLink::write32(uint32_t addr, std::span<const uint32_t> words, bool fixed) { write(addr, words, false, fixed); }
void SpiLink::write16(uint32_t addr, std::span<const uint32_t> words, bool fixed) { write(addr, words, true, fixed); }

std::vector<uint32_t> SpiLink::read(uint32_t addr, int count, bool half, bool fixed) {
  // Reads of at most kMaxRead words: far inside the length over which the
  // CRC keeps Hamming distance 4, and short enough that a frame hit by a bit
  // error is cheap to send again (rtl/fpga/README.md).
  std::vector<uint32_t> out;
  out.reserve(static_cast<size_t>(count));
  const size_t size = half ? 2 : 4;
  while (count > 0) {
    const int n = std::min(count, frame::kMaxRead);
    const auto f = read_frame(addr, n, half, fixed);
    const size_t end = frame::kReadData + static_cast<size_t>(n) * size;
    std::string last;
    for (int attempt = 1;; ++attempt) {
      const auto miso = master_.transfer(f);
      const uint16_t want = crc16(std::span(miso).first(end));
      if (miso[frame::kReadAck] == frame::kAckOk && want == be16(miso, end)) {
        status_ = miso[0];
        for (int i = 0; i < n; ++i) {
          uint32_t w = 0;
          for (size_t b = 0; b < size; ++b) w = (w << 8) | miso[frame::kReadData + static_cast<size_t>(i) * size + b];
          out.push_back(w);
        }
        break;
      }
      if (attempt == max_attempts_)
        throw LinkError(describe("read", addr, static_cast<size_t>(n), half, fixed) + " failed on all " +
                        std::to_string(attempt) + " attempts (last: ack " + hex(miso[frame::kReadAck], 2) + ", CRC " +
                        hex(be16(miso, end), 4) + " where the bytes give " + hex(want, 4) + ")");
      ++retries_;
    }
    count -= n;
    if (!fixed) addr += static_cast<uint32_t>(n);
  }
  return out;
}

std::vector<uint32_t> SpiLink::read32(uint32_t addr, int count, bool fixed) { return read(addr, count, false, fixed); }
std::vector<uint32_t> SpiLink::read16(uint32_t addr, int count, bool fixed) { return read(addr, count, true, fixed); }

void SpiLink::write_all(const std::vector<std::pair<uint32_t, uint32_t>>& writes) {
  size_t i = 0;
  while (i < writes.size()) {
    size_t j = i + 1;
    bool fits16 = writes[i].second <= 0xFFFFu;
    while (j < writes.size() && writes[j].first == writes[j - 1].first + 1 && (writes[j].second <= 0xFFFFu) == fits16)
      ++j;
    std::vector<uint32_t> words;
    for (size_t k = i; k < j; ++k) words.push_back(writes[k].second);
    if (fits16) write16(writes[i].first, words);
    else write32(writes[i].first, words);
    i = j;
  }
}

void SpiHostPort::write(uint32_t addr, uint32_t data) { link_.write32(addr, std::span(&data, 1)); }

uint32_t SpiHostPort::read(uint32_t addr) { return link_.read32(addr, 1)[0]; }

uint32_t SpiHostPort::step() {
  write(hls::address(hls::kRegionReg, hls::kRegCtrl), 1u);
  for (uint64_t n = 0;; ++n) {
    if (n == budget_) throw std::runtime_error("lw_ice40_top: step not done after " + std::to_string(n) + " polls");
    const uint8_t s = link_.poll();
    ++polls_;
    if ((s & status::kTagMask) != status::kTag)
      throw std::runtime_error("lw_ice40_top: bad status byte " + std::to_string(s));
    if ((s & status::kBusy) == 0 && (s & status::kDone) != 0) break;
  }
  return read(hls::address(hls::kRegionReg, hls::kRegCycles));
}

}  // namespace lockworm::fpga
