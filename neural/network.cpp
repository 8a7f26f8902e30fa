#include "neural/network.hpp"

#include <cmath>
#include <sstream>

#include "hls/lw_host_port.hpp"

namespace lockworm::neural {
namespace {

double v_scale(const hls::Formats& f) { return std::ldexp(1.0, f.v_frac); }
double k_scale(const hls::Formats& f) { return std::ldexp(1.0, f.k_frac); }
double v_max(const hls::Formats& f) { return (std::ldexp(1.0, f.v_width() - 1) - 1.0) / v_scale(f); }
double v_min(const hls::Formats& f) { return -std::ldexp(1.0, f.v_width() - 1) / v_scale(f); }
double k_max(const hls::Formats& f) { return (std::ldexp(1.0, f.k_width() - 1) - 1.0) / k_scale(f); }
double k_min(const hls::Formats& f) { return -std::ldexp(1.0, f.k_width() - 1) / k_scale(f); }

std::string fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// Range checks that name the formats in use: "the V format (Q7.8)".
struct Checker {
  hls::Formats f;
  int32_t v(double mV, const std::string& what) const {
    if (!std::isfinite(mV) || mV < v_min(f) || mV > v_max(f))
      throw NetworkError(what + " = " + fmt(mV) + " mV is outside the V format (Q" + std::to_string(hls::kVInt) +
                         "." + std::to_string(f.v_frac) + "): allowed " + fmt(v_min(f)) + " .. " + fmt(v_max(f)) +
                         " mV");
    return to_v(mV, f);
  }
  int32_t k(double value, const std::string& what, const std::string& hint) const {
    if (!std::isfinite(value) || value < k_min(f) || value > k_max(f))
      throw NetworkError(what + " = " + fmt(value) + " is outside the K format (Q" + std::to_string(hls::kKInt) + "." +
                         std::to_string(f.k_frac) + "): allowed " + fmt(k_min(f)) + " .. " + fmt(k_max(f)) + hint);
    return to_k(value, f);
  }
};

// Per-step gain of a conductance on a neuron: dt * g / C (nS, pF -> 1e3).
double gain(double g_nS, double c_pF, double dt_s) { return dt_s * g_nS / c_pF * 1e3; }

}  // namespace

int32_t to_v(double mV, const hls::Formats& f) {
  return static_cast<int32_t>(hls::saturate(static_cast<int64_t>(std::llround(mV * v_scale(f))), f.v_width()));
}
int32_t to_k(double value, const hls::Formats& f) {
  return static_cast<int32_t>(hls::saturate(static_cast<int64_t>(std::llround(value * k_scale(f))), f.k_width()));
}
double from_v(int32_t v, const hls::Formats& f) { return v / v_scale(f); }
double from_k(int32_t k, const hls::Formats& f) { return k / k_scale(f); }

int Network::find(const std::string& name) const {
  for (std::size_t i = 0; i < neurons.size(); ++i)
    if (neurons[i].name == name) return static_cast<int>(i);
  return -1;
}

// The messages are the ones every backend gives (compile() calls this first).
void validate(const Network& net, double dt_s) {
  const int n = static_cast<int>(net.neurons.size());
  const auto finite = [](double x, const std::string& what) {
    if (!std::isfinite(x)) throw NetworkError(what + " must be finite, got " + fmt(x));
  };
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) throw NetworkError("neural dt must be positive, got " + fmt(dt_s));
  if (net.muscle_count < 0)
    throw NetworkError("muscle_count = " + std::to_string(net.muscle_count) + "; must be >= 0");
  finite(net.excitatory_reversal_mV, "excitatory_reversal_mV");
  finite(net.inhibitory_reversal_mV, "inhibitory_reversal_mV");
  finite(net.sigmoid_half_mV, "sigmoid_half_mV");
  if (!(net.muscle_tau_s > 0.0) || !std::isfinite(net.muscle_tau_s))
    throw NetworkError("muscle_tau_s must be positive, got " + fmt(net.muscle_tau_s));
  if (!(net.theta_max >= 0.0) || !std::isfinite(net.theta_max))
    throw NetworkError("theta_max must be >= 0, got " + fmt(net.theta_max));
  if (!(net.sigmoid_slope_mV > 0.0) || !std::isfinite(net.sigmoid_slope_mV))
    throw NetworkError("sigmoid_slope_mV must be positive, got " + fmt(net.sigmoid_slope_mV));

  for (const Neuron& nr : net.neurons) {
    const std::string who = "neuron " + nr.name;
    if (!(nr.capacitance_pF > 0.0) || !std::isfinite(nr.capacitance_pF))
      throw NetworkError(who + ": capacitance_pF must be positive");
    if (!(nr.leak_nS >= 0.0) || !std::isfinite(nr.leak_nS)) throw NetworkError(who + ": leak_nS must be >= 0");
    finite(nr.rest_mV, who + ": rest_mV");
    if (!std::isnan(nr.initial_mV)) finite(nr.initial_mV, who + ": initial_mV");
    if (nr.model == NeuronModel::bistable) {
      finite(nr.on_mV, who + ": on_mV");
      finite(nr.off_mV, who + ": off_mV");
      if (!(nr.off_mV < nr.on_mV))
        throw NetworkError(who + ": bistable needs off_mV < on_mV (got " + fmt(nr.off_mV) + " >= " +
                           fmt(nr.on_mV) + ")");
    }
  }
  const auto check_index = [n](int i, const std::string& what) {
    if (i < 0 || i >= n)
      throw NetworkError(what + " refers to neuron index " + std::to_string(i) + "; allowed 0 .. " +
                         std::to_string(n - 1));
  };
  for (const ChemicalSynapse& syn : net.chemical) {
    check_index(syn.pre, "chemical synapse");
    check_index(syn.post, "chemical synapse");
    if (!(syn.conductance_nS >= 0.0) || !std::isfinite(syn.conductance_nS))
      throw NetworkError("synapse " + net.neurons[static_cast<std::size_t>(syn.pre)].name + " -> " +
                         net.neurons[static_cast<std::size_t>(syn.post)].name + ": conductance must be >= 0");
  }
  for (const GapJunction& gap : net.gap) {
    check_index(gap.a, "gap junction");
    check_index(gap.b, "gap junction");
    if (!(gap.conductance_nS >= 0.0) || !std::isfinite(gap.conductance_nS))
      throw NetworkError("gap junction: conductance must be >= 0");
  }
  for (const NeuromuscularJunction& j : net.muscle) {
    check_index(j.neuron, "neuromuscular junction");
    if (j.muscle < 0 || j.muscle >= net.muscle_count)
      throw NetworkError("neuromuscular junction refers to muscle index " + std::to_string(j.muscle) +
                         "; allowed 0 .. " + std::to_string(net.muscle_count - 1));
    finite(j.weight, "neuromuscular junction " + net.neurons[static_cast<std::size_t>(j.neuron)].name + ": weight");
  }
}

CompiledNetwork compile(const Network& net, double dt_s, const hls::Formats& f) {
  validate(net, dt_s);
  if (!hls::formats_allowed(f))
    throw NetworkError("engine formats " + hls::format_name(f) + " are outside the allowed v_frac " +
                       std::to_string(hls::kVFracMin) + ".." + std::to_string(hls::kVFracMax) + ", k_frac " +
                       std::to_string(hls::kKFracMin) + ".." + std::to_string(hls::kKFracMax));
  const Checker check{f};
  const auto checked_v = [&check](double mV, const std::string& what) { return check.v(mV, what); };
  const auto checked_k = [&check](double k, const std::string& what, const std::string& hint) {
    return check.k(k, what, hint);
  };
  const int n = static_cast<int>(net.neurons.size());
  if (n > hls::kMaxNeurons)
    throw NetworkError("network has " + std::to_string(n) + " neurons; the engine holds at most " +
                       std::to_string(hls::kMaxNeurons));
  if (net.muscle_count < 0 || net.muscle_count > hls::kMaxMuscles)
    throw NetworkError("muscle_count = " + std::to_string(net.muscle_count) + "; allowed 0 .. " +
                       std::to_string(hls::kMaxMuscles));
  const std::string dt_hint = "; use a smaller neural dt (now " + fmt(dt_s) + " s)";

  CompiledNetwork out{std::make_unique<hls::EngineConfig>(), std::make_unique<hls::EngineState>(), 0, f};
  hls::EngineConfig& c = *out.config;
  hls::EngineState& s = *out.state;
  c.n_neurons = static_cast<uint16_t>(n);
  c.n_muscles = static_cast<uint16_t>(net.muscle_count);
  c.e_exc = checked_v(net.excitatory_reversal_mV, "excitatory_reversal_mV");
  c.e_inh = checked_v(net.inhibitory_reversal_mV, "inhibitory_reversal_mV");
  c.muscle_alpha = checked_k(dt_s / net.muscle_tau_s, "muscle dt/tau", dt_hint);
  c.theta_max = checked_k(net.theta_max, "theta_max", "");

  // The activation table: s at the centre of each 1-LSB-of-index bin of V.
  const double bin_mV = std::ldexp(1.0, f.v_width() - hls::kSigBits) / v_scale(f);  // 1 mV at every v_frac
  for (int i = 0; i < hls::kSigmoidSize; ++i) {
    const double v = (i - hls::kSigmoidSize / 2 + 0.5) * bin_mV;
    c.sigmoid[i] = to_k(1.0 / (1.0 + std::exp(-(v - net.sigmoid_half_mV) / net.sigmoid_slope_mV)), f);
  }

  for (int i = 0; i < n; ++i) {
    const Neuron& nr = net.neurons[static_cast<std::size_t>(i)];
    const std::string who = "neuron " + nr.name;
    c.k_leak[i] = checked_k(gain(nr.leak_nS, nr.capacitance_pF, dt_s), who + ": leak gain dt*gL/C", dt_hint);
    c.e_leak[i] = checked_v(nr.rest_mV, who + ": rest_mV");
    c.type[i] = nr.model == NeuronModel::bistable ? 1 : 0;
    c.v_on[i] = checked_v(nr.on_mV, who + ": on_mV");
    c.v_off[i] = checked_v(nr.off_mV, who + ": off_mV");
    s.v[i] = std::isnan(nr.initial_mV) ? c.e_leak[i] : checked_v(nr.initial_mV, who + ": initial_mV");
    s.on[i] = nr.model == NeuronModel::bistable && nr.initially_on ? 1 : 0;
  }

  // Entries sorted by target: each neuron's chemical inputs in list order,
  // then its gap partners in list order.
  std::vector<std::vector<uint32_t>> rows(static_cast<std::size_t>(n));
  std::vector<double> row_gain(static_cast<std::size_t>(n), 0.0);
  for (const ChemicalSynapse& syn : net.chemical) {
    const Neuron& post = net.neurons[static_cast<std::size_t>(syn.post)];
    const std::string who = "synapse " + net.neurons[static_cast<std::size_t>(syn.pre)].name + " -> " + post.name;
    const double k = gain(syn.conductance_nS, post.capacitance_pF, dt_s);
    const int kind = syn.cls == SynapseClass::inhibitory ? hls::kKindInh : hls::kKindExc;
    rows[static_cast<std::size_t>(syn.post)].push_back(
        hls::make_entry(f, kind, syn.pre, checked_k(k, who + ": gain dt*g/C", dt_hint)));
    row_gain[static_cast<std::size_t>(syn.post)] += k;
  }
  for (const GapJunction& gap : net.gap) {
    for (const auto& [self, other] : {std::pair{gap.a, gap.b}, std::pair{gap.b, gap.a}}) {
      const Neuron& nr = net.neurons[static_cast<std::size_t>(self)];
      const std::string who = "gap junction " + nr.name + " - " + net.neurons[static_cast<std::size_t>(other)].name;
      const double k = gain(gap.conductance_nS, nr.capacitance_pF, dt_s);
      rows[static_cast<std::size_t>(self)].push_back(
          hls::make_entry(f, hls::kKindGap, other, checked_k(k, who + ": gain dt*g/C", dt_hint)));
      row_gain[static_cast<std::size_t>(self)] += k;
    }
  }
  std::vector<std::vector<uint32_t>> muscle_rows(static_cast<std::size_t>(net.muscle_count));
  for (const NeuromuscularJunction& j : net.muscle) {
    const std::string who = "neuromuscular junction " + net.neurons[static_cast<std::size_t>(j.neuron)].name;
    muscle_rows[static_cast<std::size_t>(j.muscle)].push_back(
        hls::make_entry(f, hls::kKindExc, j.neuron, checked_k(j.weight, who + ": weight", "")));
  }

  int ptr = 0;
  const auto append = [&](const std::vector<uint32_t>& row) {
    if (ptr + static_cast<int>(row.size()) > hls::kMaxEntries)
      throw NetworkError("network needs more than " + std::to_string(hls::kMaxEntries) +
                         " connection entries (the engine's capacity)");
    for (uint32_t e : row) c.entry[ptr++] = e;
    return static_cast<uint16_t>(ptr);
  };
  for (int i = 0; i < n; ++i) {
    c.row_end[i] = append(rows[static_cast<std::size_t>(i)]);
    // The engine sums each target's gains in K; beyond its range they saturate.
    if (row_gain[static_cast<std::size_t>(i)] > k_max(f)) ++out.saturating_targets;
  }
  for (int m = 0; m < net.muscle_count; ++m) c.muscle_row_end[m] = append(muscle_rows[static_cast<std::size_t>(m)]);
  return out;
}

}  // namespace lockworm::neural
