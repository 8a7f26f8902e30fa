// The `float` backend: the engine's step (docs/neural-engine.md) in double
// precision, with nothing rounded and nothing saturated, so that its
// difference from the rtl/hls backends is their quantisation error and
// nothing else. The semantics it must share with the fixed-point engine are
// what makes that difference meaningful:
//  - forward Euler with the same per-step gains dt*g/C of the target neuron;
//  - every neuron from the old state (double buffer), then every muscle from
//    the new state;
//  - bistable latches switched on the new V, their outputs exactly 0 or 1;
//  - theta clamped to 0 first, then to theta_max.
// What it deliberately does differently: s(V) is the logistic itself, not
// the engine's 256-entry table of it, because the table is one of the
// quantisations being measured.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/backend.hpp"

namespace lockworm::engine {

// The backends run the networks of neural/: its vocabulary is theirs.
using namespace neural;
namespace {

std::string fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// The same expression as compile()'s (nS / pF * s -> factor 1e3), so both
// backends start from the identical gain before the fixed point rounds it.
double gain(double g_nS, double c_pF, double dt_s) { return dt_s * g_nS / c_pF * 1e3; }

// One input of a target: the gain dt*g/C it has on that target and the
// neuron it reads.
struct Input {
  int pre = 0;
  double k = 0.0;
};

// An input on its way into the rows: the target it acts on, and the input.
struct Targeted {
  int target = 0;
  Input input;
};

// Inputs grouped by target in compressed rows: row i is
// [begin[i], begin[i + 1]). A step walks each list once, O(entries).
struct Rows {
  std::vector<std::size_t> begin;
  std::vector<Input> inputs;

  // Two passes (count, then place) keep the inputs' list order within a row.
  static Rows build(int rows, const std::vector<Targeted>& items) {
    Rows r;
    r.begin.assign(static_cast<std::size_t>(rows) + 1, 0);
    for (const Targeted& t : items) ++r.begin[static_cast<std::size_t>(t.target) + 1];
    for (std::size_t i = 1; i < r.begin.size(); ++i) r.begin[i] += r.begin[i - 1];
    r.inputs.resize(r.begin.back());
    std::vector<std::size_t> fill(r.begin.begin(), r.begin.end() - 1);
    for (const Targeted& t : items) r.inputs[fill[static_cast<std::size_t>(t.target)]++] = t.input;
    return r;
  }
};

class FloatBackend final : public NeuralBackend {
 public:
  FloatBackend(const Network& net, double dt_s) {
    validate(net, dt_s);
    const std::size_t n = net.neurons.size();
    neurons_ = static_cast<int>(n);
    muscles_ = net.muscle_count;
    e_exc_ = net.excitatory_reversal_mV;
    e_inh_ = net.inhibitory_reversal_mV;
    half_ = net.sigmoid_half_mV;
    slope_ = net.sigmoid_slope_mV;
    alpha_ = dt_s / net.muscle_tau_s;
    theta_max_ = net.theta_max;

    k_leak_.resize(n);
    e_leak_.resize(n);
    for (const Neuron& nr : net.neurons) names_.push_back(nr.name);
    bistable_.resize(n);
    v_on_.resize(n);
    v_off_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Neuron& nr = net.neurons[i];
      k_leak_[i] = gain(nr.leak_nS, nr.capacitance_pF, dt_s);
      e_leak_[i] = nr.rest_mV;
      bistable_[i] = nr.model == NeuronModel::bistable;
      v_on_[i] = nr.on_mV;
      v_off_[i] = nr.off_mV;
    }
    const auto cap = [&net](int i) { return net.neurons[static_cast<std::size_t>(i)].capacitance_pF; };

    // Excitatory and inhibitory inputs in separate rows: each class is one
    // conductance sum multiplied by its own driving force, as in the engine.
    std::vector<Targeted> exc, inh, gap, muscle;
    for (const ChemicalSynapse& s : net.chemical)
      (s.cls == SynapseClass::inhibitory ? inh : exc)
          .push_back({s.post, {s.pre, gain(s.conductance_nS, cap(s.post), dt_s)}});
    // A gap junction acts on both sides, each through its own C: one record
    // per side, like the two entries the compiler emits.
    for (const GapJunction& g : net.gap) {
      gap.push_back({g.a, {g.b, gain(g.conductance_nS, cap(g.a), dt_s)}});
      gap.push_back({g.b, {g.a, gain(g.conductance_nS, cap(g.b), dt_s)}});
    }
    for (const NeuromuscularJunction& j : net.muscle) muscle.push_back({j.muscle, {j.neuron, j.weight}});
    exc_ = Rows::build(neurons_, exc);
    inh_ = Rows::build(neurons_, inh);
    gap_ = Rows::build(neurons_, gap);
    muscle_ = Rows::build(muscles_, muscle);

    // The initial state compile() loads, so both backends start together.
    v_.resize(n);
    on_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Neuron& nr = net.neurons[i];
      v_[i] = std::isnan(nr.initial_mV) ? nr.rest_mV : nr.initial_mV;
      on_[i] = bistable_[i] && nr.initially_on ? 1 : 0;
    }
    v_next_.resize(n);
    on_next_.assign(n, 0);
    out_.resize(n);
    refresh_outputs();
    drive_.assign(n, 0.0);
    theta_.assign(static_cast<std::size_t>(muscles_), 0.0);
  }

  std::string name() const override { return "float"; }
  int neuron_count() const override { return neurons_; }
  int muscle_count() const override { return muscles_; }

  // Any double is in range here, so nothing saturates and nothing is
  // counted; a non-finite drive propagates as IEEE arithmetic does.
  void set_drive(int neuron, double mV) override { drive_.at(static_cast<std::size_t>(neuron)) = mV; }

  void step() override {
    const std::size_t n = v_.size();
    for (std::size_t i = 0; i < n; ++i) {
      const double v = v_[i];
      double dv = k_leak_[i] * (e_leak_[i] - v + drive_[i]);
      dv += weighted_sum(exc_, i) * (e_exc_ - v);
      dv += weighted_sum(inh_, i) * (e_inh_ - v);
      // k*(Vj - V) per partner rather than the engine's GV - G*V: equal in
      // exact arithmetic, which the engine's integers are, but in double the
      // difference of two large sums would cancel digits.
      for (std::size_t e = gap_.begin[i]; e < gap_.begin[i + 1]; ++e) {
        const Input& in = gap_.inputs[e];
        dv += in.k * (v_[static_cast<std::size_t>(in.pre)] - v);
      }
      const double v_next = v + dv;
      v_next_[i] = v_next;
      on_next_[i] = bistable_[i] && (v_next >= v_on_[i] || (v_next > v_off_[i] && on_[i] != 0)) ? 1 : 0;
    }
    // Forward Euler diverges once a neuron's per-step gain dt (gL + g)/C
    // passes 2; say so rather than hand the body silent garbage. A stable
    // step stays within its inputs' range (reversals, rest, drive), so the
    // bound grows with the drive: a huge drive is not a divergence.
    for (std::size_t i = 0; i < n; ++i)
      if (!(std::abs(v_next_[i]) <= kDivergedMV + 10.0 * std::abs(drive_[i])))
        throw NeuralDivergenceError("float backend: " + names_[i] + " reached V = " + fmt(v_next_[i]) +
                                    " mV: forward Euler diverged; a smaller neural dt (the per-step gain dt (gL + g) / C "
                                    "must stay below 2) or smaller conductances");
    v_.swap(v_next_);
    on_.swap(on_next_);

    // Muscles see the state just computed, so theta(n) follows V(n); the
    // same outputs are the old state of the next step.
    refresh_outputs();
    for (std::size_t m = 0; m < theta_.size(); ++m) {
      const double drive = weighted_sum(muscle_, m);
      double theta = theta_[m] + alpha_ * (drive - theta_[m]);
      if (theta < 0.0) theta = 0.0;
      if (theta > theta_max_) theta = theta_max_;
      theta_[m] = theta;
    }
  }

  double potential_mV(int neuron) const override { return v_.at(static_cast<std::size_t>(neuron)); }
  bool latched(int neuron) const override { return on_.at(static_cast<std::size_t>(neuron)) != 0; }
  double theta(int muscle) const override { return theta_.at(static_cast<std::size_t>(muscle)); }
  uint32_t last_step_cycles() const override { return 0; }
  int64_t saturations() const override { return 0; }

  EngineSnapshot snapshot() const override {
    EngineSnapshot s{"float", {}, {}};
    s.reals.insert(s.reals.end(), v_.begin(), v_.end());
    s.reals.insert(s.reals.end(), theta_.begin(), theta_.end());
    s.reals.insert(s.reals.end(), drive_.begin(), drive_.end());
    s.integers.assign(on_.begin(), on_.end());
    return s;
  }

  void restore(const EngineSnapshot& s) override {
    const std::size_t want = v_.size() + theta_.size() + drive_.size();
    if (s.backend != "float" || s.reals.size() != want || s.integers.size() != on_.size())
      throw std::invalid_argument("restore: the snapshot is of a " + s.backend + " engine with " +
                                  std::to_string(s.reals.size()) + " values; this float engine needs " +
                                  std::to_string(want));
    auto r = s.reals.begin();
    std::copy_n(r, v_.size(), v_.begin());
    std::copy_n(r + static_cast<std::ptrdiff_t>(v_.size()), theta_.size(), theta_.begin());
    std::copy_n(r + static_cast<std::ptrdiff_t>(v_.size() + theta_.size()), drive_.size(), drive_.begin());
    for (std::size_t i = 0; i < on_.size(); ++i) on_[i] = s.integers[i] != 0 ? 1 : 0;
    refresh_outputs();
  }

 private:
  double output(std::size_t i, double v, bool on) const {
    if (bistable_[i]) return on ? 1.0 : 0.0;
    return 1.0 / (1.0 + std::exp(-(v - half_) / slope_));
  }

  // Once per neuron and step rather than once per input: exp() dominates.
  void refresh_outputs() {
    for (std::size_t i = 0; i < v_.size(); ++i) out_[i] = output(i, v_[i], on_[i] != 0);
  }

  // Sum of k * out(pre) over row `r`.
  double weighted_sum(const Rows& rows, std::size_t r) const {
    double s = 0.0;
    for (std::size_t e = rows.begin[r]; e < rows.begin[r + 1]; ++e)
      s += rows.inputs[e].k * out_[static_cast<std::size_t>(rows.inputs[e].pre)];
    return s;
  }

  int neurons_ = 0;
  int muscles_ = 0;
  double e_exc_ = 0.0, e_inh_ = 0.0;
  double half_ = 0.0, slope_ = 1.0;
  double alpha_ = 0.0, theta_max_ = 0.0;
  std::vector<double> k_leak_, e_leak_, v_on_, v_off_;
  std::vector<bool> bistable_;
  Rows exc_, inh_, gap_, muscle_;
  // Two banks of V and latches: step() reads one, writes the other, swaps.
  std::vector<double> v_, v_next_;
  std::vector<uint8_t> on_, on_next_;
  std::vector<double> out_;  // outputs of the current bank
  std::vector<double> drive_;
  std::vector<double> theta_;
  std::vector<std::string> names_;
};

}  // namespace

std::unique_ptr<NeuralBackend> make_float_backend(const Network& network, double dt_s) {
  return std::make_unique<FloatBackend>(network, dt_s);
}

}  // namespace lockworm::engine
