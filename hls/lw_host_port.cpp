#include "hls/lw_host_port.hpp"

#include <algorithm>
#include <string>

namespace lockworm::hls {
namespace {

constexpr uint32_t kOffsetMask = (1u << kRegionShift) - 1;
constexpr uint32_t kRowEndMask = 0x7FFFu;  // 15-bit row-end fields

uint32_t region_depth(uint32_t region) {
  switch (region) {
    case kRegionReg: return kRegMaxMuscles + 1;
    case kRegionV:
    case kRegionIExt:
    case kRegionKLeak:
    case kRegionELeak:
    case kRegionRowEnd:
    case kRegionType:
    case kRegionVOn:
    case kRegionVOff: return kMaxNeurons;
    case kRegionSigmoid: return kSigmoidSize;
    case kRegionEntry: return kMaxEntries;
    case kRegionTheta:
    case kRegionMRowEnd: return kMaxMuscles;
    default: return 0;
  }
}

uint32_t u16(int16_t v) { return static_cast<uint16_t>(v); }

}  // namespace

int entries_visited(const EngineConfig& c) {
  int ptr = 0;
  const int n = std::min<int>(c.n_neurons, kMaxNeurons);
  const int m = std::min<int>(c.n_muscles, kMaxMuscles);
  for (int i = 0; i < n; ++i) ptr = std::max(ptr, std::min<int>(c.row_end[i], kMaxEntries));
  for (int i = 0; i < m; ++i) ptr = std::max(ptr, std::min<int>(c.muscle_row_end[i], kMaxEntries));
  return ptr;
}

uint32_t step_cycles(int neurons, int muscles, int entries) {
  return static_cast<uint32_t>(17 * neurons + 12 * muscles + entries + 3);
}

uint32_t step_cycles(const EngineConfig& c) {
  return step_cycles(std::min<int>(c.n_neurons, kMaxNeurons), std::min<int>(c.n_muscles, kMaxMuscles),
                     entries_visited(c));
}

std::vector<std::pair<uint32_t, uint32_t>> configuration_writes(const EngineConfig& c, const EngineState& s) {
  std::vector<std::pair<uint32_t, uint32_t>> w;
  const auto reg = [&](uint32_t r, uint32_t v) { w.emplace_back(address(kRegionReg, r), v); };
  reg(kRegNNeurons, c.n_neurons);
  reg(kRegNMuscles, c.n_muscles);
  reg(kRegEExc, u16(c.e_exc));
  reg(kRegEInh, u16(c.e_inh));
  reg(kRegMAlpha, u16(c.muscle_alpha));
  reg(kRegThetaMax, u16(c.theta_max));
  const int n = std::min<int>(c.n_neurons, kMaxNeurons);
  const int m = std::min<int>(c.n_muscles, kMaxMuscles);
  for (int i = 0; i < n; ++i) w.emplace_back(address(kRegionV, i), u16(s.v[i]) | (uint32_t{s.on[i]} << 16));
  for (int i = 0; i < n; ++i) w.emplace_back(address(kRegionIExt, i), u16(s.i_ext[i]));
  for (int i = 0; i < n; ++i) w.emplace_back(address(kRegionKLeak, i), u16(c.k_leak[i]));
  for (int i = 0; i < n; ++i) w.emplace_back(address(kRegionELeak, i), u16(c.e_leak[i]));
  for (int i = 0; i < n; ++i) w.emplace_back(address(kRegionRowEnd, i), c.row_end[i]);
  for (int i = 0; i < n; ++i) w.emplace_back(address(kRegionType, i), c.type[i]);
  for (int i = 0; i < n; ++i) w.emplace_back(address(kRegionVOn, i), u16(c.v_on[i]));
  for (int i = 0; i < n; ++i) w.emplace_back(address(kRegionVOff, i), u16(c.v_off[i]));
  for (int i = 0; i < kSigmoidSize; ++i) w.emplace_back(address(kRegionSigmoid, i), u16(c.sigmoid[i]));
  const int entries = entries_visited(c);
  for (int i = 0; i < entries; ++i) w.emplace_back(address(kRegionEntry, i), c.entry[i]);
  for (int i = 0; i < m; ++i) w.emplace_back(address(kRegionTheta, i), u16(s.theta[i]));
  for (int i = 0; i < m; ++i) w.emplace_back(address(kRegionMRowEnd, i), c.muscle_row_end[i]);
  return w;
}

void load(HostPort& port, const EngineConfig& config, const EngineState& state) {
  for (const auto& [addr, data] : configuration_writes(config, state)) port.write(addr, data);
}

HlsHostPort::HlsHostPort() : config_(std::make_unique<EngineConfig>()), state_(std::make_unique<EngineState>()) {}

void HlsHostPort::write(uint32_t addr, uint32_t data) {
  const uint32_t region = (addr >> kRegionShift) & 0xFu;
  const uint32_t off = addr & kOffsetMask;
  if (off >= region_depth(region)) {
    error_ = true;
    return;
  }
  EngineConfig& c = *config_;
  EngineState& s = *state_;
  const auto i16 = [data] { return static_cast<int16_t>(data & 0xFFFFu); };
  switch (region) {
    case kRegionReg:
      switch (off) {
        case kRegCtrl:
          if (data & (1u << kCtrlHangBit)) arm_hang_fault();
          if (data & kCtrlStart) step();
          break;
        case kRegStatus:
          if (data & kStatusAccessError) error_ = false;
          break;
        case kRegNNeurons: c.n_neurons = static_cast<uint16_t>(data & 0x3FFu); break;
        case kRegNMuscles: c.n_muscles = static_cast<uint16_t>(data & 0xFFu); break;
        case kRegEExc: c.e_exc = i16(); break;
        case kRegEInh: c.e_inh = i16(); break;
        case kRegMAlpha: c.muscle_alpha = i16(); break;
        case kRegThetaMax: c.theta_max = i16(); break;
        default: break;  // read-only registers ignore writes
      }
      break;
    case kRegionV:
      s.v[off] = i16();
      s.on[off] = static_cast<uint8_t>((data >> 16) & 1u);
      break;
    case kRegionIExt: s.i_ext[off] = i16(); break;
    case kRegionKLeak: c.k_leak[off] = i16(); break;
    case kRegionELeak: c.e_leak[off] = i16(); break;
    case kRegionRowEnd: c.row_end[off] = static_cast<uint16_t>(data & kRowEndMask); break;
    case kRegionType: c.type[off] = static_cast<uint8_t>(data & 1u); break;
    case kRegionVOn: c.v_on[off] = i16(); break;
    case kRegionVOff: c.v_off[off] = i16(); break;
    case kRegionSigmoid: c.sigmoid[off] = i16(); break;
    case kRegionEntry: c.entry[off] = data; break;
    case kRegionTheta: s.theta[off] = i16(); break;
    case kRegionMRowEnd: c.muscle_row_end[off] = static_cast<uint16_t>(data & kRowEndMask); break;
    default: break;
  }
}

uint32_t HlsHostPort::read(uint32_t addr) {
  const uint32_t region = (addr >> kRegionShift) & 0xFu;
  const uint32_t off = addr & kOffsetMask;
  if (off >= region_depth(region)) {
    error_ = true;
    return 0;
  }
  const EngineConfig& c = *config_;
  const EngineState& s = *state_;
  switch (region) {
    case kRegionReg:
      switch (off) {
        case kRegId: return kIdValue;
        case kRegStatus: return (error_ ? kStatusAccessError : 0u) | (done_ ? kStatusDone : 0u);
        case kRegNNeurons: return c.n_neurons;
        case kRegNMuscles: return c.n_muscles;
        case kRegEExc: return u16(c.e_exc);
        case kRegEInh: return u16(c.e_inh);
        case kRegMAlpha: return u16(c.muscle_alpha);
        case kRegThetaMax: return u16(c.theta_max);
        case kRegCycles: return cycles_;
        case kRegSteps: return steps_;
        case kRegMaxNeurons: return kMaxNeurons;
        case kRegMaxEntries: return kMaxEntries;
        case kRegMaxMuscles: return kMaxMuscles;
        default: return 0;
      }
    case kRegionV: return u16(s.v[off]) | (uint32_t{s.on[off]} << 16);
    case kRegionIExt: return u16(s.i_ext[off]);
    case kRegionKLeak: return u16(c.k_leak[off]);
    case kRegionELeak: return u16(c.e_leak[off]);
    case kRegionRowEnd: return c.row_end[off];
    case kRegionType: return c.type[off];
    case kRegionVOn: return u16(c.v_on[off]);
    case kRegionVOff: return u16(c.v_off[off]);
    case kRegionSigmoid: return u16(c.sigmoid[off]);
    case kRegionEntry: return c.entry[off];
    case kRegionTheta: return u16(s.theta[off]);
    case kRegionMRowEnd: return c.muscle_row_end[off];
    default: return 0;
  }
}

uint32_t HlsHostPort::step() {
  // The C++ model cannot hang; it reports what the RTL's host would see.
  if (take_hang_fault())
    throw EngineHangError("lw_engine (hls model): step " + std::to_string(steps_ + 1) +
                          " did not finish: hang fault injected");
  engine_step(*config_, *state_);
  cycles_ = step_cycles(*config_);
  ++steps_;
  done_ = true;
  return cycles_;
}

}  // namespace lockworm::hls
