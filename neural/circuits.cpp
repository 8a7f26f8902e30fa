#include "neural/circuits.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>

#include "neural/connectome.hpp"
#include "neural/csv.hpp"
#include "anatomy/muscles.hpp"
#include "anatomy/neurons.hpp"

namespace lockworm::neural {
namespace {

// Membrane: C = 1 pF, gL = 0.1 nS (tau = 10 ms), rest -35 mV. The B- and
// A-type neurons are bistable between -30 and -20 mV: a command drive
// brings them into that band, where the bend ahead of them decides.
constexpr double kOn = -20.0;
constexpr double kOff = -30.0;

int add(Network& net, const std::string& name, NeuronModel model, double c_pF = 1.0) {
  Neuron n;
  n.name = name;
  n.model = model;
  n.capacitance_pF = c_pF;
  n.leak_nS = 0.1 * c_pF;  // every neuron has tau = 10 ms
  n.rest_mV = -35.0;
  n.on_mV = kOn;
  n.off_mV = kOff;
  net.neurons.push_back(n);
  return static_cast<int>(net.neurons.size()) - 1;
}

int muscle(const char* quadrant, int number) {
  const std::string name = std::string(quadrant) + (number < 10 ? "0" : "") + std::to_string(number);
  return anatomy::muscle_index(name);  // -1 for MVL24, which does not exist
}

}  // namespace

const char* to_string(Sense sense) {
  switch (sense) {
    case Sense::gentle_touch_anterior: return "gentle touch, anterior";
    case Sense::gentle_touch_posterior: return "gentle touch, posterior";
    case Sense::harsh_touch_anterior: return "harsh touch, anterior";
    case Sense::harsh_touch_posterior: return "harsh touch, posterior";
    case Sense::attractant_rise: return "attractant rising";
    case Sense::attractant_fall: return "attractant falling";
    case Sense::repellent: return "repellent";
    case Sense::warmth: return "warmth";
  }
  return "?";
}

Circuit motor_circuit(const MotorCircuitOptions& options) {
  if (options.units < 2 || options.units > 24)
    throw NetworkError("motor circuit: units = " + std::to_string(options.units) + "; allowed 2 .. 24");
  if (!(options.field_body_lengths > 0.0 && options.field_body_lengths <= 1.0))
    throw NetworkError("motor circuit: field_body_lengths must be in (0, 1]");
  if (!(options.oscillator_tau_s >= 0.05 && options.oscillator_tau_s <= 20.0))
    throw NetworkError("motor circuit: oscillator_tau_s must be in [0.05, 20] s");
  if (!(options.muscle_tau_s > 0.0 && options.muscle_tau_s <= 10.0))
    throw NetworkError("motor circuit: muscle_tau_s must be in (0, 10] s");
  Circuit c;
  c.name = "motor-circuit";
  Network& net = c.network;
  net.muscle_count = anatomy::kMuscleCount;
  // D-type outputs are quiet at rest and saturate when a B/A-type partner is on.
  net.sigmoid_half_mV = -25.0;
  net.sigmoid_slope_mV = 3.0;
  net.theta_max = 1.0;
  net.muscle_tau_s = options.muscle_tau_s;

  // Command interneurons: 5 pF so that their many gap junctions keep the
  // per-step gain below one at 1 ms.
  const int avb = add(net, "AVB", NeuronModel::graded, 5.0);
  const int ava = add(net, "AVA", NeuronModel::graded, 5.0);
  c.forward_command = {avb};
  c.backward_command = {ava};

  // Half-centre oscillator. OSCD and OSCV rest at -10 mV, above their latch's
  // on threshold, so whichever is not held down by the other is on; the one
  // that is on charges its slow neuron (tau = oscillator_tau_s), whose
  // inhibition finally pushes it below its off threshold and releases the
  // other. OSCD starts on, which gives the first bend its side.
  const int osc_d = add(net, "OSCD", NeuronModel::bistable);
  const int osc_v = add(net, "OSCV", NeuronModel::bistable);
  const int slow_d = add(net, "SLOWD", NeuronModel::graded);
  const int slow_v = add(net, "SLOWV", NeuronModel::graded);
  net.neurons[static_cast<std::size_t>(osc_d)].initially_on = true;
  const double slow_leak_nS = 1e-3 / options.oscillator_tau_s;  // 1 pF over tau
  for (int o : {osc_d, osc_v}) net.neurons[static_cast<std::size_t>(o)].rest_mV = -10.0;
  for (int o : {slow_d, slow_v}) net.neurons[static_cast<std::size_t>(o)].leak_nS = slow_leak_nS;
  net.chemical.push_back({osc_d, osc_v, SynapseClass::inhibitory, 0.2});
  net.chemical.push_back({osc_v, osc_d, SynapseClass::inhibitory, 0.2});
  net.chemical.push_back({osc_d, slow_d, SynapseClass::excitatory, slow_leak_nS});
  net.chemical.push_back({osc_v, slow_v, SynapseClass::excitatory, slow_leak_nS});
  net.chemical.push_back({slow_d, osc_d, SynapseClass::inhibitory, 0.1});
  net.chemical.push_back({slow_v, osc_v, SynapseClass::inhibitory, 0.1});
  // The oscillator's dorsal half turns a dorsal motor neuron on and the
  // ventral one off, and vice versa; a neuron only latches when its command
  // has brought it into its band, so the head unit follows for forward
  // crawling and the tail unit for backward.
  const auto follow_oscillator = [&](int dorsal, int ventral) {
    constexpr double kDrive = 0.1;  // nS
    net.chemical.push_back({osc_d, dorsal, SynapseClass::excitatory, kDrive});
    net.chemical.push_back({osc_v, dorsal, SynapseClass::inhibitory, kDrive});
    net.chemical.push_back({osc_v, ventral, SynapseClass::excitatory, kDrive});
    net.chemical.push_back({osc_d, ventral, SynapseClass::inhibitory, kDrive});
  };

  // Sensory neurons and their route to the command interneurons. At -45 mV
  // their output is ~0.1 %: an unstimulated worm's commands are unchanged.
  const auto sensor = [&](const char* name, Sense sense, int excites, int inhibits, double nS) {
    const int n = add(net, name, NeuronModel::graded);
    net.neurons[static_cast<std::size_t>(n)].rest_mV = -45.0;
    c.sensors.push_back({n, sense});
    net.chemical.push_back({n, excites, SynapseClass::excitatory, nS});
    if (inhibits >= 0) net.chemical.push_back({n, inhibits, SynapseClass::inhibitory, nS});
  };
  sensor("ALM", Sense::gentle_touch_anterior, ava, avb, 2.0);  // the ALML/R pair
  sensor("AVM", Sense::gentle_touch_anterior, ava, avb, 1.0);
  sensor("PLM", Sense::gentle_touch_posterior, avb, ava, 2.0);  // the PLML/R pair
  sensor("PVM", Sense::gentle_touch_posterior, avb, ava, 0.25);
  sensor("FLP", Sense::harsh_touch_anterior, ava, avb, 2.0);  // the FLPL/R pair
  sensor("PVD", Sense::harsh_touch_posterior, avb, ava, 2.0);  // the PVDL/R pair
  sensor("ASEL", Sense::attractant_rise, avb, -1, 1.0);
  sensor("ASER", Sense::attractant_fall, ava, avb, 1.0);
  sensor("ASH", Sense::repellent, ava, avb, 1.0);
  sensor("AFD", Sense::warmth, ava, avb, 1.0);

  const int units = options.units;
  const double field = options.field_body_lengths;
  for (int u = 0; u < units; ++u) {
    const std::string tag = "_u" + std::to_string(u + 1);
    const int db = add(net, "DB" + tag, NeuronModel::bistable);
    const int vb = add(net, "VB" + tag, NeuronModel::bistable);
    const int da = add(net, "DA" + tag, NeuronModel::bistable);
    const int va = add(net, "VA" + tag, NeuronModel::bistable);
    const int dd = add(net, "DD" + tag, NeuronModel::graded);
    const int vd = add(net, "VD" + tag, NeuronModel::graded);
    const double front = static_cast<double>(u) / units;
    const double back = static_cast<double>(u + 1) / units;
    // A dorsal neuron senses the ventral side's stretch (a dorsal bend) ahead
    // of its unit, a ventral neuron the dorsal side's.
    if (u == 0) {
      follow_oscillator(db, vb);
    } else {
      c.proprioceptors.push_back({db, true, std::max(0.0, front - field), front});
      c.proprioceptors.push_back({vb, false, std::max(0.0, front - field), front});
    }
    if (u == units - 1) {
      follow_oscillator(da, va);
    } else {
      c.proprioceptors.push_back({da, true, back, std::min(1.0, back + field)});
      c.proprioceptors.push_back({va, false, back, std::min(1.0, back + field)});
    }

    // Commands reach their motor neurons through gap junctions (half of the
    // command's depolarisation at equal conductance).
    for (int m : {db, vb}) net.gap.push_back({avb, m, 0.1});
    for (int m : {da, va}) net.gap.push_back({ava, m, 0.1});
    // Cross-inhibition: a dorsal excitor drives the ventral D-type neuron,
    // which relaxes the ventral muscles, and vice versa.
    net.chemical.push_back({db, vd, SynapseClass::excitatory, 0.3});
    net.chemical.push_back({da, vd, SynapseClass::excitatory, 0.3});
    net.chemical.push_back({vb, dd, SynapseClass::excitatory, 0.3});
    net.chemical.push_back({va, dd, SynapseClass::excitatory, 0.3});

    // Each unit owns an equal share of the 24 muscle positions.
    const int first = u * 24 / units + 1;
    const int last = (u + 1) * 24 / units;
    for (int k = first; k <= last; ++k) {
      for (const char* q : {"MDL", "MDR"}) {
        net.muscle.push_back({db, muscle(q, k), 1.0});
        net.muscle.push_back({da, muscle(q, k), 1.0});
        net.muscle.push_back({dd, muscle(q, k), -1.0});
      }
      for (const char* q : {"MVL", "MVR"}) {
        const int m = muscle(q, k);
        if (m < 0) continue;
        net.muscle.push_back({vb, m, 1.0});
        net.muscle.push_back({va, m, 1.0});
        net.muscle.push_back({vd, m, -1.0});
      }
    }
  }
  return c;
}

Circuit connectome_circuit(const std::filesystem::path& dir) {
  ConnectomeOptions options;
  options.dir = dir;
  Circuit c;
  c.name = "connectome";
  c.network = load_connectome(options);
  Network& net = c.network;

  // Where each neuron sits along the body (WormAtlas soma position).
  const neural::CsvTable table = neural::read_csv(dir / "neurons.csv");
  const auto col = table.columns({"neuron", "soma_position_ap"});
  const auto position = [&](const std::string& name) {
    for (const neural::CsvRecord& r : table.records)
      if (r.fields[col[0]] == name && !r.fields[col[1]].empty()) return std::stod(r.fields[col[1]]);
    throw NetworkError(table.source + ": no soma_position_ap for " + name);
  };
  const double field = MotorCircuitOptions{}.field_body_lengths;
  for (std::size_t i = 0; i < net.neurons.size(); ++i) {
    Neuron& n = net.neurons[i];
    const bool db = n.name.rfind("DB", 0) == 0, vb = n.name.rfind("VB", 0) == 0;
    const bool da = n.name.rfind("DA", 0) == 0, va = n.name.rfind("VA", 0) == 0;
    if (!(db || vb || da || va)) continue;
    n.model = NeuronModel::bistable;
    n.on_mV = kOn;
    n.off_mV = kOff;
    // The motor circuit's rule: copy the bend ahead in the direction of
    // travel (a dorsal neuron senses the ventral side's stretch).
    const double at = position(n.name);
    const int id = static_cast<int>(i);
    if (db || vb) c.proprioceptors.push_back({id, db, std::max(0.0, at - field), at});
    else c.proprioceptors.push_back({id, da, at, std::min(1.0, at + field)});
  }
  const std::pair<const char*, Sense> senses[] = {
      {"ALML", Sense::gentle_touch_anterior},  {"ALMR", Sense::gentle_touch_anterior},
      {"AVM", Sense::gentle_touch_anterior},   {"PLML", Sense::gentle_touch_posterior},
      {"PLMR", Sense::gentle_touch_posterior}, {"PVM", Sense::gentle_touch_posterior},
      {"FLPL", Sense::harsh_touch_anterior},   {"FLPR", Sense::harsh_touch_anterior},
      {"PVDL", Sense::harsh_touch_posterior},  {"PVDR", Sense::harsh_touch_posterior},
      {"ASEL", Sense::attractant_rise},        {"AWAL", Sense::attractant_rise},
      {"AWAR", Sense::attractant_rise},        {"ASER", Sense::attractant_fall},
      {"AWCL", Sense::attractant_fall},        {"AWCR", Sense::attractant_fall},
      {"ASHL", Sense::repellent},              {"ASHR", Sense::repellent},
      {"AFDL", Sense::warmth},                 {"AFDR", Sense::warmth}};
  for (const auto& [name, sense] : senses)
    if (const int n = net.find(name); n >= 0) c.sensors.push_back({n, sense});
  c.forward_command = {net.find("AVBL"), net.find("AVBR")};
  c.backward_command = {net.find("AVAL"), net.find("AVAR")};
  return c;
}

void override_neurons(Circuit& c, const std::vector<NeuronOverride>& overrides) {
  for (const NeuronOverride& o : overrides) {
    bool found = false;
    for (Neuron& n : c.network.neurons) {
      if (n.name != o.neurons && !anatomy::in_class(n.name, o.neurons)) continue;
      found = true;
      if (o.model) n.model = *o.model;
      if (o.capacitance_pF) n.capacitance_pF = *o.capacitance_pF;
      if (o.leak_nS) n.leak_nS = *o.leak_nS;
      if (o.rest_mV) n.rest_mV = *o.rest_mV;
      if (o.on_mV) n.on_mV = *o.on_mV;
      if (o.off_mV) n.off_mV = *o.off_mV;
    }
    if (!found) throw NetworkError("'" + o.neurons + "' names no neuron or neuron class of the " + c.name + " circuit");
  }
}

std::vector<std::string> ablate(Circuit& c, const std::vector<std::string>& names) {
  Network& net = c.network;
  std::vector<bool> gone(net.neurons.size(), false);
  for (const std::string& entry : names) {
    bool found = false;
    for (std::size_t i = 0; i < net.neurons.size(); ++i)
      if (net.neurons[i].name == entry || anatomy::in_class(net.neurons[i].name, entry)) found = gone[i] = true;
    if (!found) throw NetworkError("'" + entry + "' names no neuron or neuron class of the " + c.name + " circuit");
  }
  std::vector<int> renumber(net.neurons.size(), -1);
  std::vector<Neuron> kept;
  std::vector<std::string> removed;
  for (std::size_t i = 0; i < net.neurons.size(); ++i) {
    if (gone[i]) {
      removed.push_back(net.neurons[i].name);
    } else {
      renumber[i] = static_cast<int>(kept.size());
      kept.push_back(net.neurons[i]);
    }
  }
  const auto alive = [&](int id) { return renumber[static_cast<std::size_t>(id)] >= 0; };
  const auto to = [&](int id) { return renumber[static_cast<std::size_t>(id)]; };
  net.neurons = std::move(kept);
  std::erase_if(net.chemical, [&](const ChemicalSynapse& s) { return !alive(s.pre) || !alive(s.post); });
  for (ChemicalSynapse& s : net.chemical) s = {to(s.pre), to(s.post), s.cls, s.conductance_nS};
  std::erase_if(net.gap, [&](const GapJunction& g) { return !alive(g.a) || !alive(g.b); });
  for (GapJunction& g : net.gap) g = {to(g.a), to(g.b), g.conductance_nS};
  std::erase_if(net.muscle, [&](const NeuromuscularJunction& m) { return !alive(m.neuron); });
  for (NeuromuscularJunction& m : net.muscle) m.neuron = to(m.neuron);
  std::erase_if(c.proprioceptors, [&](const Proprioceptor& p) { return !alive(p.neuron); });
  for (Proprioceptor& p : c.proprioceptors) p.neuron = to(p.neuron);
  std::erase_if(c.sensors, [&](const SensoryNeuron& t) { return !alive(t.neuron); });
  for (SensoryNeuron& t : c.sensors) t.neuron = to(t.neuron);
  for (std::vector<int>* command : {&c.forward_command, &c.backward_command}) {
    std::erase_if(*command, [&](int id) { return !alive(id); });
    for (int& id : *command) id = to(id);
  }
  return removed;
}

}  // namespace lockworm::neural
