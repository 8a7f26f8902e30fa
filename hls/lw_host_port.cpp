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


}  // namespace

namespace {

// The row-end walk both counts share: f(length) for every row, in order.
template <class F>
void walk_rows(const EngineConfig& c, F&& row) {
  int ptr = 0;
  const auto visit = [&](uint16_t row_end) {
    const int end = std::min<int>(row_end, kMaxEntries);
    row(std::max(0, end - ptr));
    ptr = std::max(ptr, end);
  };
  const int n = std::min<int>(c.n_neurons, kMaxNeurons);
  const int m = std::min<int>(c.n_muscles, kMaxMuscles);
  for (int i = 0; i < n; ++i) visit(c.row_end[i]);
  for (int i = 0; i < m; ++i) visit(c.muscle_row_end[i]);
}

}  // namespace

int entries_visited(const EngineConfig& c) {
  int entries = 0;
  walk_rows(c, [&](int length) { entries += length; });
  return entries;
}

uint32_t step_cycles(const EngineConfig& c) {
  uint32_t cycles = kStepOverheadCycles;
  walk_rows(c, [&](int length) { cycles += static_cast<uint32_t>(length / 2 + 1); });
  return cycles;
}

uint32_t step_cycles_at_most(int neurons, int muscles, int entries) {
  return static_cast<uint32_t>(entries / 2 + neurons + muscles) + kStepOverheadCycles;
}

std::string format_name(const Formats& f) {
  return "V Q" + std::to_string(kVInt) + "." + std::to_string(f.v_frac) + " / K Q" + std::to_string(kKInt) + "." +
         std::to_string(f.k_frac);
}

std::vector<std::pair<uint32_t, uint32_t>> configuration_writes(const Formats& f, const EngineConfig& c,
                                                                const EngineState& s) {
  const int vw = f.v_width();
  const int kw = f.k_width();
  const auto v = [vw](int32_t x) { return low_bits(static_cast<uint32_t>(x), vw); };
  const auto k = [kw](int32_t x) { return low_bits(static_cast<uint32_t>(x), kw); };
  std::vector<std::pair<uint32_t, uint32_t>> w;
  const auto reg = [&](uint32_t r, uint32_t value) { w.emplace_back(address(kRegionReg, r), value); };
  reg(kRegNNeurons, c.n_neurons);
  reg(kRegNMuscles, c.n_muscles);
  reg(kRegEExc, v(c.e_exc));
  reg(kRegEInh, v(c.e_inh));
  reg(kRegMAlpha, k(c.muscle_alpha));
  reg(kRegThetaMax, k(c.theta_max));
  const int n = std::min<int>(c.n_neurons, kMaxNeurons);
  const int m = std::min<int>(c.n_muscles, kMaxMuscles);
  for (int i = 0; i < n; ++i) w.emplace_back(address(kRegionV, i), v(s.v[i]) | (uint32_t{s.on[i]} << vw));
  for (int i = 0; i < n; ++i) w.emplace_back(address(kRegionIExt, i), v(s.i_ext[i]));
  for (int i = 0; i < n; ++i) w.emplace_back(address(kRegionKLeak, i), k(c.k_leak[i]));
  for (int i = 0; i < n; ++i) w.emplace_back(address(kRegionELeak, i), v(c.e_leak[i]));
  for (int i = 0; i < n; ++i) w.emplace_back(address(kRegionRowEnd, i), c.row_end[i]);
  for (int i = 0; i < n; ++i) w.emplace_back(address(kRegionType, i), c.type[i]);
  for (int i = 0; i < n; ++i) w.emplace_back(address(kRegionVOn, i), v(c.v_on[i]));
  for (int i = 0; i < n; ++i) w.emplace_back(address(kRegionVOff, i), v(c.v_off[i]));
  for (int i = 0; i < kSigmoidSize; ++i) w.emplace_back(address(kRegionSigmoid, i), k(c.sigmoid[i]));
  const int entries = entries_visited(c);
  for (int i = 0; i < entries; ++i) w.emplace_back(address(kRegionEntry, i), c.entry[i]);
  for (int i = 0; i < m; ++i) w.emplace_back(address(kRegionTheta, i), k(s.theta[i]));
  for (int i = 0; i < m; ++i) w.emplace_back(address(kRegionMRowEnd, i), c.muscle_row_end[i]);
  return w;
}

void load(HostPort& port, const Formats& formats, const EngineConfig& config, const EngineState& state) {
  for (const auto& [addr, data] : configuration_writes(formats, config, state)) port.write(addr, data);
}

HlsHostPort::HlsHostPort(const Formats& formats)
    : formats_(formats), config_(std::make_unique<EngineConfig>()), state_(std::make_unique<EngineState>()) {
  if (!formats_allowed(formats))
    throw std::invalid_argument("HlsHostPort: formats " + format_name(formats) + " are outside the allowed v_frac " +
                                std::to_string(kVFracMin) + ".." + std::to_string(kVFracMax) + ", k_frac " +
                                std::to_string(kKFracMin) + ".." + std::to_string(kKFracMax));
}

void HlsHostPort::write(uint32_t addr, uint32_t data) {
  const uint32_t region = (addr >> kRegionShift) & 0xFu;
  const uint32_t off = addr & kOffsetMask;
  if (off >= region_depth(region)) {
    error_ = true;
    return;
  }
  EngineConfig& c = *config_;
  EngineState& s = *state_;
  const int vw = formats_.v_width();
  const auto v = [data, vw] { return sign_extend(data, vw); };
  const auto k = [data, this] { return sign_extend(data, formats_.k_width()); };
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
        case kRegNNeurons:
          c.n_neurons = static_cast<uint16_t>(data & 0x3FFu);
          cycles_known_ = false;
          break;
        case kRegNMuscles:
          c.n_muscles = static_cast<uint16_t>(data & 0xFFu);
          cycles_known_ = false;
          break;
        case kRegEExc: c.e_exc = v(); break;
        case kRegEInh: c.e_inh = v(); break;
        case kRegMAlpha: c.muscle_alpha = k(); break;
        case kRegThetaMax: c.theta_max = k(); break;
        default: break;  // read-only registers ignore writes
      }
      break;
    case kRegionV:
      s.v[off] = v();
      s.on[off] = static_cast<uint8_t>((data >> vw) & 1u);
      break;
    case kRegionIExt: s.i_ext[off] = v(); break;
    case kRegionKLeak: c.k_leak[off] = k(); break;
    case kRegionELeak: c.e_leak[off] = v(); break;
    case kRegionRowEnd:
      c.row_end[off] = static_cast<uint16_t>(data & kRowEndMask);
      cycles_known_ = false;
      break;
    case kRegionType: c.type[off] = static_cast<uint8_t>(data & 1u); break;
    case kRegionVOn: c.v_on[off] = v(); break;
    case kRegionVOff: c.v_off[off] = v(); break;
    case kRegionSigmoid: c.sigmoid[off] = k(); break;
    case kRegionEntry: c.entry[off] = data; break;
    case kRegionTheta: s.theta[off] = k(); break;
    case kRegionMRowEnd:
      c.muscle_row_end[off] = static_cast<uint16_t>(data & kRowEndMask);
      cycles_known_ = false;
      break;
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
  const int vw = formats_.v_width();
  const auto v = [vw](int32_t x) { return low_bits(static_cast<uint32_t>(x), vw); };
  const auto k = [this](int32_t x) { return low_bits(static_cast<uint32_t>(x), formats_.k_width()); };
  switch (region) {
    case kRegionReg:
      switch (off) {
        case kRegId: return kIdValue;
        case kRegStatus: return (error_ ? kStatusAccessError : 0u) | (done_ ? kStatusDone : 0u);
        case kRegNNeurons: return c.n_neurons;
        case kRegNMuscles: return c.n_muscles;
        case kRegEExc: return v(c.e_exc);
        case kRegEInh: return v(c.e_inh);
        case kRegMAlpha: return k(c.muscle_alpha);
        case kRegThetaMax: return k(c.theta_max);
        case kRegCycles: return cycles_;
        case kRegSteps: return steps_;
        case kRegMaxNeurons: return kMaxNeurons;
        case kRegMaxEntries: return kMaxEntries;
        case kRegMaxMuscles: return kMaxMuscles;
        default: return 0;
      }
    case kRegionV: return v(s.v[off]) | (uint32_t{s.on[off]} << vw);
    case kRegionIExt: return v(s.i_ext[off]);
    case kRegionKLeak: return k(c.k_leak[off]);
    case kRegionELeak: return v(c.e_leak[off]);
    case kRegionRowEnd: return c.row_end[off];
    case kRegionType: return c.type[off];
    case kRegionVOn: return v(c.v_on[off]);
    case kRegionVOff: return v(c.v_off[off]);
    case kRegionSigmoid: return k(c.sigmoid[off]);
    case kRegionEntry: return c.entry[off];
    case kRegionTheta: return k(s.theta[off]);
    case kRegionMRowEnd: return c.muscle_row_end[off];
    default: return 0;
  }
}

uint32_t HlsHostPort::step() {
  // The C++ model cannot hang; it reports what the RTL's host would see.
  if (take_hang_fault())
    throw EngineHangError("lw_engine (hls model): step " + std::to_string(steps_ + 1) +
                          " did not finish: hang fault injected");
  engine_step(formats_, *config_, *state_);
  if (!cycles_known_) {
    cycles_ = step_cycles(*config_);
    cycles_known_ = true;
  }
  ++steps_;
  done_ = true;
  return cycles_;
}

}  // namespace lockworm::hls
