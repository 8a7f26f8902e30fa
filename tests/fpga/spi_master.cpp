#include "tests/fpga/spi_master.hpp"

#include <verilated.h>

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
  set_pins(true, false, false);
  top_->eval();
  for (int i = 0; i < kResetClocks; ++i) tick();
}

Board::~Board() { top_->final(); }

void Board::tick() {
  top_->clk_i = 1;
  top_->eval();
  top_->clk_i = 0;
  top_->eval();
  ++cycles_;
}

void Board::set_pins(bool cs_n, bool sck, bool mosi) {
  top_->spi_cs_ni = cs_n;
  top_->spi_sck_i = sck;
  top_->spi_mosi_i = mosi;
}

bool Board::miso() const { return top_->spi_miso_o != 0; }
bool Board::done_pin() const { return top_->done_o != 0; }
bool Board::led_red_on() const { return top_->led_red_no == 0; }
bool Board::led_green_on() const { return top_->led_green_no == 0; }

SpiMaster::SpiMaster(Board& board, const SpiTiming& timing) : board_(board), timing_(timing), rng_(timing.seed) {
  if (timing.half_min < 2 || timing.half_max < timing.half_min)
    throw std::invalid_argument("SpiTiming: need 2 <= half_min <= half_max (SCK at most clk/4)");
}

void SpiMaster::wait(int clocks) {
  for (int i = 0; i < clocks; ++i) board_.tick();
}

int SpiMaster::half() {
  if (timing_.half_max == timing_.half_min) return timing_.half_min;
  return std::uniform_int_distribution<int>(timing_.half_min, timing_.half_max)(rng_);
}

std::vector<uint8_t> SpiMaster::transfer(std::span<const uint8_t> mosi) {
  return transfer_bits(mosi, mosi.size() * 8);
}

std::vector<uint8_t> SpiMaster::transfer_bits(std::span<const uint8_t> mosi, size_t bits) {
  const auto bit_of = [&](size_t i) { return ((mosi[i / 8] >> (7 - i % 8)) & 1u) != 0; };
  std::vector<uint8_t> miso((bits + 7) / 8, 0);
  board_.set_pins(false, false, bits > 0 && bit_of(0));
  wait(timing_.cs_setup);
  for (size_t i = 0; i < bits; ++i) {
    if (i > 0) {
      // Mode 0: MOSI changes with the falling edge, half a period before the
      // rise that samples it.
      board_.set_pins(false, false, bit_of(i));
      wait(half());
    }
    board_.set_pins(false, true, bit_of(i));
    if (board_.miso()) miso[i / 8] |= static_cast<uint8_t>(0x80u >> (i % 8));
    wait(half());
  }
  board_.set_pins(false, false, false);
  wait(timing_.cs_hold);
  board_.set_pins(true, false, false);
  wait(timing_.cs_idle);
  bits_ += bits;
  return miso;
}

namespace {
void put_header(std::vector<uint8_t>& f, uint8_t command, uint32_t addr) {
  f.push_back(command);
  f.push_back(static_cast<uint8_t>(addr >> 16));
  f.push_back(static_cast<uint8_t>(addr >> 8));
  f.push_back(static_cast<uint8_t>(addr));
}
uint8_t command(bool read, bool half, bool fixed) {
  return static_cast<uint8_t>(cmd::kValid | (read ? cmd::kRead : 0) | (fixed ? cmd::kFixed : 0) |
                              (half ? cmd::kHalf : 0));
}
}  // namespace

std::vector<uint8_t> SpiLink::write_frame(uint32_t addr, std::span<const uint32_t> words, bool half, bool fixed) {
  std::vector<uint8_t> f;
  put_header(f, command(false, half, fixed), addr);
  for (uint32_t w : words) {
    if (!half) {
      f.push_back(static_cast<uint8_t>(w >> 24));
      f.push_back(static_cast<uint8_t>(w >> 16));
    }
    f.push_back(static_cast<uint8_t>(w >> 8));
    f.push_back(static_cast<uint8_t>(w));
  }
  return f;
}

std::vector<uint8_t> SpiLink::read_frame(uint32_t addr, int count, bool half, bool fixed, int extra_words) {
  std::vector<uint8_t> f;
  put_header(f, command(true, half, fixed), addr);
  f.push_back(static_cast<uint8_t>(count >> 8));
  f.push_back(static_cast<uint8_t>(count));
  f.push_back(0);  // dummy: the slave fetches the first word
  f.resize(f.size() + static_cast<size_t>(count + extra_words) * (half ? 2 : 4), 0);
  return f;
}

uint8_t SpiLink::poll() {
  const uint8_t nop = cmd::kNop;
  status_ = master_.transfer(std::span(&nop, 1))[0];
  return status_;
}

void SpiLink::write32(uint32_t addr, std::span<const uint32_t> words, bool fixed) {
  status_ = master_.transfer(write_frame(addr, words, false, fixed))[0];
}

void SpiLink::write16(uint32_t addr, std::span<const uint32_t> words, bool fixed) {
  status_ = master_.transfer(write_frame(addr, words, true, fixed))[0];
}

std::vector<uint32_t> SpiLink::read(uint32_t addr, int count, bool half, bool fixed) {
  constexpr int kMaxCount = 0xFFFF;
  std::vector<uint32_t> out;
  out.reserve(static_cast<size_t>(count));
  while (count > 0) {
    const int n = count < kMaxCount ? count : kMaxCount;
    const auto miso = master_.transfer(read_frame(addr, n, half, fixed));
    status_ = miso[0];
    const size_t size = half ? 2 : 4;
    for (int i = 0; i < n; ++i) {
      uint32_t w = 0;
      for (size_t b = 0; b < size; ++b) w = (w << 8) | miso[7 + static_cast<size_t>(i) * size + b];
      out.push_back(w);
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
