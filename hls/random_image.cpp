#include "hls/random_image.hpp"

#include <algorithm>

namespace lockworm::hls {
namespace {

int32_t random_word(std::mt19937_64& rng, double extreme_fraction, int lo, int hi) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double r = u(rng);
  if (r < extreme_fraction * 0.5) return hi;
  if (r < extreme_fraction) return lo;
  return std::uniform_int_distribution<int>(lo, hi)(rng);
}

// Word limits of a format `width` bits wide, and `mV` millivolts in V words.
int max_word(int width) { return (1 << (width - 1)) - 1; }
int min_word(int width) { return -(1 << (width - 1)); }
int mv_words(const hls::Formats& f, int mV) { return mV << f.v_frac; }

}  // namespace

void random_engine(std::mt19937_64& rng, const RandomSpec& spec, hls::EngineConfig& c, hls::EngineState& s,
                   const hls::Formats& f) {
  c = hls::EngineConfig{};
  s = hls::EngineState{};
  const double x = spec.extreme_fraction;
  const int v_lo = min_word(f.v_width()), v_hi = max_word(f.v_width());
  const int k_lo = min_word(f.k_width()), k_hi = max_word(f.k_width());
  c.n_neurons = static_cast<uint16_t>(spec.neurons);
  c.n_muscles = static_cast<uint16_t>(spec.muscles);
  // Mostly plausible magnitudes (potentials within +-100 mV, gains below
  // 0.5), with the format limits mixed in.
  c.e_exc = random_word(rng, x, v_lo, v_hi);
  c.e_inh = random_word(rng, x, v_lo, v_hi);
  c.muscle_alpha = random_word(rng, x, k_lo, k_hi);
  c.theta_max = random_word(rng, x, k_lo, k_hi);
  for (int i = 0; i < hls::kSigmoidSize; ++i) c.sigmoid[i] = random_word(rng, x, k_lo, k_hi);
  for (int i = 0; i < spec.neurons; ++i) {
    c.k_leak[i] = random_word(rng, x, k_lo, k_hi);
    c.e_leak[i] = random_word(rng, x, -mv_words(f, 100), mv_words(f, 100));
    c.type[i] = static_cast<uint8_t>(std::uniform_int_distribution<int>(0, 2)(rng) == 0);
    c.v_on[i] = random_word(rng, x, -mv_words(f, 50), mv_words(f, 50));
    c.v_off[i] = random_word(rng, x, -mv_words(f, 50), mv_words(f, 50));
    s.v[i] = random_word(rng, x, v_lo, v_hi);
    s.on[i] = static_cast<uint8_t>(std::uniform_int_distribution<int>(0, 1)(rng));
    s.i_ext[i] = random_word(rng, x, v_lo, v_hi);
  }
  std::uniform_int_distribution<int> pick_neuron(0, spec.neurons - 1);
  std::uniform_int_distribution<int> pick_kind(0, 15);
  const int total = spec.entries + spec.muscle_entries;
  for (int e = 0; e < total; ++e) {
    const int k = pick_kind(rng);
    const int kind = k < 6 ? hls::kKindExc : k < 11 ? hls::kKindInh : k < 15 ? hls::kKindGap : 3;
    c.entry[e] = hls::make_entry(f, kind, pick_neuron(rng), random_word(rng, x, k_lo, k_hi));
  }
  // Row ends: a random monotone split, with an occasional end that points
  // backwards (the engine must skip such a row the same way in both twins).
  const auto split = [&](int count, int from, int to, uint16_t* ends) {
    std::vector<int> cut(static_cast<std::size_t>(count));
    for (int& v : cut) v = std::uniform_int_distribution<int>(from, to)(rng);
    std::sort(cut.begin(), cut.end());
    if (count > 0) cut.back() = to;
    for (int i = 0; i < count; ++i) {
      int end = cut[static_cast<std::size_t>(i)];
      if (std::uniform_real_distribution<double>(0.0, 1.0)(rng) < x * 0.3) end = from;
      ends[i] = static_cast<uint16_t>(end);
    }
  };
  split(spec.neurons, 0, spec.entries, c.row_end);
  split(spec.muscles, spec.entries, total, c.muscle_row_end);
  for (int m = 0; m < spec.muscles; ++m) s.theta[m] = random_word(rng, x, 0, k_hi);
}

std::vector<std::pair<uint32_t, uint32_t>> random_inputs(std::mt19937_64& rng, int neurons, double extreme_fraction,
                                                         const hls::Formats& f) {
  std::vector<std::pair<uint32_t, uint32_t>> w;
  std::uniform_int_distribution<int> count(0, std::min(neurons, 8));
  std::uniform_int_distribution<int> pick(0, neurons - 1);
  for (int k = count(rng); k > 0; --k)
    w.emplace_back(hls::address(hls::kRegionIExt, static_cast<uint32_t>(pick(rng))),
                   hls::low_bits(static_cast<uint32_t>(random_word(rng, extreme_fraction, min_word(f.v_width()),
                                                                   max_word(f.v_width()))),
                                 f.v_width()));
  return w;
}

std::vector<uint32_t> read_outputs(hls::HostPort& port, int neurons, int muscles) {
  std::vector<uint32_t> out;
  out.reserve(static_cast<std::size_t>(neurons + muscles + 3));
  for (int i = 0; i < neurons; ++i) out.push_back(port.read(hls::address(hls::kRegionV, i)));
  for (int m = 0; m < muscles; ++m) out.push_back(port.read(hls::address(hls::kRegionTheta, m)));
  out.push_back(port.read(hls::address(hls::kRegionReg, hls::kRegCycles)));
  out.push_back(port.read(hls::address(hls::kRegionReg, hls::kRegSteps)));
  out.push_back(port.read(hls::address(hls::kRegionReg, hls::kRegStatus)));
  return out;
}

}  // namespace lockworm::hls
