#include "bridge/circuits.hpp"

#include <algorithm>
#include <cmath>

#include "bridge/connectome.hpp"
#include "bridge/csv.hpp"
#include "physics/body.hpp"

namespace lockworm::neural {
namespace {

// Membrane: C = 1 pF, gL = 0.1 nS (tau = 10 ms), rest -35 mV. The B- and
// A-type neurons are bistable between -30 and -20 mV: a command drive
// brings them into that band, where their own side's stretch decides.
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
  return physics::muscle_index(name);  // -1 for MVL24, which does not exist
}

}  // namespace

Circuit motor_circuit(const MotorCircuitOptions& options) {
  if (options.units < 1 || options.units > 24)
    throw NetworkError("motor circuit: units = " + std::to_string(options.units) + "; allowed 1 .. 24");
  if (!(options.field_body_lengths > 0.0 && options.field_body_lengths <= 1.0))
    throw NetworkError("motor circuit: field_body_lengths must be in (0, 1]");
  Circuit c;
  c.name = "motor-circuit";
  Network& net = c.network;
  net.muscle_count = physics::kMuscleCount;
  // D-type outputs are quiet at rest and saturate when a B/A-type partner is on.
  net.sigmoid_half_mV = -25.0;
  net.sigmoid_slope_mV = 3.0;
  net.theta_max = 1.0;
  net.muscle_tau_s = 0.1;

  // Command interneurons: 5 pF so that their many gap junctions keep the
  // per-step gain below one at 1 ms.
  const int avb = add(net, "AVB", NeuronModel::graded, 5.0);
  const int ava = add(net, "AVA", NeuronModel::graded, 5.0);
  c.forward_command = {avb};
  c.backward_command = {ava};

  const int units = options.units;
  const double field = options.field_body_lengths;
  for (int u = 0; u < units; ++u) {
    const std::string tag = "_u" + std::to_string(u + 1);
    const int db = add(net, "DB" + tag, NeuronModel::bistable);
    // The body starts straight and symmetric; the head unit's dorsal B-type
    // neuron starts on so that the first bend has a side.
    if (u == 0) {
      net.neurons[static_cast<std::size_t>(db)].initially_on = true;
      net.neurons[static_cast<std::size_t>(db)].initial_mV = 0.5 * (kOn + kOff);
    }
    const int vb = add(net, "VB" + tag, NeuronModel::bistable);
    const int da = add(net, "DA" + tag, NeuronModel::bistable);
    const int va = add(net, "VA" + tag, NeuronModel::bistable);
    const int dd = add(net, "DD" + tag, NeuronModel::graded);
    const int vd = add(net, "VD" + tag, NeuronModel::graded);
    const double at = (u + 0.5) / units;
    c.proprioceptors.push_back({db, false, at, std::min(1.0, at + field)});
    c.proprioceptors.push_back({vb, true, at, std::min(1.0, at + field)});
    c.proprioceptors.push_back({da, false, std::max(0.0, at - field), at});
    c.proprioceptors.push_back({va, true, std::max(0.0, at - field), at});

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
  const bridge::CsvTable table = bridge::read_csv(dir / "neurons.csv");
  const auto col = table.columns({"neuron", "soma_position_ap"});
  const auto position = [&](const std::string& name) {
    for (const bridge::CsvRecord& r : table.records)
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
    const double at = position(n.name);
    const int id = static_cast<int>(i);
    if (db || vb) c.proprioceptors.push_back({id, vb, at, std::min(1.0, at + field)});
    else c.proprioceptors.push_back({id, va, std::max(0.0, at - field), at});
  }
  for (const char* name : {"ALML", "ALMR", "AVM"}) c.touch.push_back({net.find(name), TouchRegion::anterior});
  for (const char* name : {"PLML", "PLMR"}) c.touch.push_back({net.find(name), TouchRegion::posterior});
  c.forward_command = {net.find("AVBL"), net.find("AVBR")};
  c.backward_command = {net.find("AVAL"), net.find("AVAR")};
  return c;
}

}  // namespace lockworm::neural
