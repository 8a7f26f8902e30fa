#include "scene/network_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "anatomy/muscles.hpp"
#include "neural/neuron_models.hpp"
#include "scene/reader.hpp"

namespace lockworm::scene {

namespace {

using nlohmann::json;
using ordered = nlohmann::ordered_json;

std::string text(Reader& r, const std::string& key, const std::string& what) {
  const json& v = r.required(key, what, "a non-empty string");
  if (!v.is_string() || v.get<std::string>().empty()) r.fail(r.key_path(key), "must be a non-empty string");
  r.resolve(key, v);
  return v.get<std::string>();
}

void read_engine(Reader e, neural::Network& net) {
  net.excitatory_reversal_mV =
      e.number("excitatory_reversal_mV", net.excitatory_reversal_mV, -200.0, 200.0, "-200..200 mV");
  net.inhibitory_reversal_mV =
      e.number("inhibitory_reversal_mV", net.inhibitory_reversal_mV, -200.0, 200.0, "-200..200 mV");
  net.sigmoid_half_mV = e.number("sigmoid_half_mV", net.sigmoid_half_mV, -200.0, 200.0, "-200..200 mV");
  net.sigmoid_slope_mV = e.number("sigmoid_slope_mV", net.sigmoid_slope_mV, 1e-3, 1e3, "1e-3..1e3 mV");
  net.muscle_tau_s = e.number("muscle_tau_s", net.muscle_tau_s, 1e-4, 10.0, "1e-4..10 s");
  net.theta_max = e.number("theta_max", net.theta_max, 0.0, 1e3, "0..1e3");
  e.finish();
}

}  // namespace

neural::Circuit parse_network(const std::string& document, const std::string& source) {
  json doc;
  try {
    doc = json::parse(document);
  } catch (const json::exception&) {
    throw SceneError(source + ": not valid JSON (a lockworm network file, docs/network-format.md)");
  }
  json resolved;
  Reader top(doc, "", source, resolved);
  const int version = top.integer("lockworm_network", 0, 0, 1000000);
  if (version != kNetworkFormatVersion)
    top.fail("lockworm_network", std::to_string(version) + " is not a version this program reads; allowed: " +
                                     std::to_string(kNetworkFormatVersion) + " (a missing key reads as 0)");
  neural::Circuit c;
  c.name = text(top, "name", "the circuit's name");
  (void)top.optional_text("description", "free text");  // for the reader of the file; a run does not need it
  neural::Network& net = c.network;
  net.muscle_count = anatomy::kMuscleCount;
  read_engine(top.child("engine"), net);

  std::map<std::string, int> index;
  top.objects("neurons", [&](Reader& n, std::size_t i) {
    neural::Neuron neuron;
    neuron.name = text(n, "name", "every neuron");
    if (!index.emplace(neuron.name, static_cast<int>(i)).second)
      n.fail(n.key_path("name"), "'" + neuron.name + "' names an earlier neuron too; allowed: each name once");
    neuron.model = *neural::neuron_model(n.choice("model", neural::to_string(neuron.model), neural::neuron_model_names()));
    neuron.capacitance_pF = n.number("capacitance_pF", neuron.capacitance_pF, 1e-3, 1e4, "1e-3..1e4 pF");
    neuron.leak_nS = n.number("leak_nS", neuron.leak_nS, 0.0, 1e4, "0..1e4 nS");
    neuron.rest_mV = n.number("rest_mV", neuron.rest_mV, -128.0, 127.0, "-128..127 mV");
    neuron.on_mV = n.number("on_mV", neuron.on_mV, -128.0, 127.0, "-128..127 mV");
    neuron.off_mV = n.number("off_mV", neuron.off_mV, -128.0, 127.0, "-128..127 mV");
    if (neuron.model == neural::NeuronModel::bistable && !(neuron.off_mV < neuron.on_mV))
      n.fail(n.key_path("off_mV"), "must be below on_mV for a bistable neuron");
    neuron.initially_on = n.boolean("initially_on", neuron.initially_on);
    if (const auto v = n.optional_number("initial_mV", -128.0, 127.0, "-128..127 mV")) neuron.initial_mV = *v;
    const int id = static_cast<int>(i);
    if (n.has("command")) {
      const bool forward = n.choice("command", "forward", {"forward", "backward"}) == "forward";
      (forward ? c.forward_command : c.backward_command).push_back(id);
    } else {
      n.find("command");
    }
    if (n.has("sense")) {
      const std::string key = n.choice("sense", "", neural::sense_keys());
      c.sensors.push_back({id, *neural::sense_from_key(key)});
    } else {
      n.find("sense");
    }
    if (n.has("proprioceptor")) {
      Reader p = n.child("proprioceptor");
      neural::Proprioceptor pr;
      pr.neuron = id;
      pr.ventral = p.choice("side", "dorsal", {"dorsal", "ventral"}) == "ventral";
      pr.from = p.number("from", 0.0, 0.0, 1.0, "0..1 (0 = head)");
      pr.to = p.number("to", 1.0, 0.0, 1.0, "0..1 (1 = tail)");
      if (!(pr.from < pr.to)) p.fail(p.key_path("to"), "must be beyond from (the field runs from..to along the body)");
      if (p.has("gain_mV")) pr.gain_mV = p.number("gain_mV", 0.0, -1e5, 1e5, "-1e5..1e5 mV per unit strain");
      p.finish();
      c.proprioceptors.push_back(pr);
    } else {
      n.find("proprioceptor");
    }
    net.neurons.push_back(neuron);
  });

  const auto neuron_ref = [&](Reader& r, const std::string& key) {
    const std::string name = text(r, key, "a neuron of this network");
    const auto it = index.find(name);
    if (it == index.end()) r.fail(r.key_path(key), "'" + name + "' is not a neuron of this network (neurons[].name)");
    return it->second;
  };
  top.objects("chemical", [&](Reader& s, std::size_t) {
    neural::ChemicalSynapse syn;
    syn.pre = neuron_ref(s, "pre");
    syn.post = neuron_ref(s, "post");
    syn.cls = s.choice("class", "excitatory", {"excitatory", "inhibitory"}) == "excitatory"
                  ? neural::SynapseClass::excitatory
                  : neural::SynapseClass::inhibitory;
    syn.conductance_nS = s.number("nS", 0.0, 0.0, 1e4, "0..1e4 nS");
    net.chemical.push_back(syn);
  });
  top.objects("gap", [&](Reader& g, std::size_t) {
    neural::GapJunction gap;
    gap.a = neuron_ref(g, "a");
    gap.b = neuron_ref(g, "b");
    if (gap.a == gap.b) g.fail(g.key_path("b"), "joins a neuron to itself; allowed: two different neurons");
    gap.conductance_nS = g.number("nS", 0.0, 0.0, 1e4, "0..1e4 nS");
    net.gap.push_back(gap);
  });
  top.objects("muscle", [&](Reader& m, std::size_t) {
    neural::NeuromuscularJunction nmj;
    nmj.neuron = neuron_ref(m, "neuron");
    const std::string muscle = text(m, "muscle", "a body-wall muscle");
    nmj.muscle = anatomy::muscle_index(muscle);
    if (nmj.muscle < 0)
      m.fail(m.key_path("muscle"), "'" + muscle + "' is not a body-wall muscle; allowed: MDL01..MDL24, MDR01..MDR24, "
                                   "MVL01..MVL23, MVR01..MVR24 (there is no MVL24)");
    nmj.weight = m.number("weight", 0.0, -1e3, 1e3, "-1e3..1e3");
    net.muscle.push_back(nmj);
  });
  top.finish();
  return c;
}

neural::Circuit read_network_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw SceneError(file.string() + ": cannot open the network file");
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw SceneError(file.string() + ": cannot read the network file");
  return parse_network(text.str(), file.string());
}

void write_network(const neural::Circuit& c, const std::string& description, std::ostream& out) {
  const neural::Network& net = c.network;
  if (net.muscle_count != anatomy::kMuscleCount)
    throw SceneError("network '" + c.name + "': muscle_count " + std::to_string(net.muscle_count) +
                     "; a network file drives the " + std::to_string(anatomy::kMuscleCount) + " body-wall muscles");
  const auto name = [&](int id) { return net.neurons.at(static_cast<std::size_t>(id)).name; };
  // The format gives a neuron one role of each kind.
  const auto once = [&](ordered& o, const char* key, ordered value, const std::string& who) {
    if (o.contains(key)) throw SceneError("network '" + c.name + "': neuron " + who + " has two of " + key + "; a network file gives each neuron one");
    o[key] = std::move(value);
  };
  ordered engine = {{"excitatory_reversal_mV", net.excitatory_reversal_mV},
                    {"inhibitory_reversal_mV", net.inhibitory_reversal_mV},
                    {"sigmoid_half_mV", net.sigmoid_half_mV},
                    {"sigmoid_slope_mV", net.sigmoid_slope_mV},
                    {"muscle_tau_s", net.muscle_tau_s},
                    {"theta_max", net.theta_max}};
  // One element a line: a file that diffs line by line.
  const auto list = [&](const char* key, const std::vector<ordered>& items, bool last) {
    out << "  \"" << key << "\": [";
    for (std::size_t i = 0; i < items.size(); ++i) out << (i ? ",\n    " : "\n    ") << items[i].dump();
    out << (items.empty() ? "]" : "\n  ]") << (last ? "\n" : ",\n");
  };
  std::vector<ordered> neurons;
  for (std::size_t i = 0; i < net.neurons.size(); ++i) {
    const neural::Neuron& n = net.neurons[i];
    const int id = static_cast<int>(i);
    ordered o = {{"name", n.name},       {"model", neural::to_string(n.model)}, {"capacitance_pF", n.capacitance_pF},
                 {"leak_nS", n.leak_nS}, {"rest_mV", n.rest_mV},               {"on_mV", n.on_mV},
                 {"off_mV", n.off_mV},   {"initially_on", n.initially_on}};
    if (!std::isnan(n.initial_mV)) o["initial_mV"] = n.initial_mV;
    for (const auto& [ids, role] : {std::pair{&c.forward_command, "forward"}, std::pair{&c.backward_command, "backward"}})
      if (std::find(ids->begin(), ids->end(), id) != ids->end()) once(o, "command", role, n.name);
    for (const neural::SensoryNeuron& s : c.sensors)
      if (s.neuron == id) once(o, "sense", neural::sense_key(s.sense), n.name);
    for (const neural::Proprioceptor& p : c.proprioceptors)
      if (p.neuron == id) {
        ordered field = {{"side", p.ventral ? "ventral" : "dorsal"}, {"from", p.from}, {"to", p.to}};
        if (p.gain_mV) field["gain_mV"] = *p.gain_mV;
        once(o, "proprioceptor", field, n.name);
      }
    neurons.push_back(std::move(o));
  }
  std::vector<ordered> chemical, gap, muscle;
  for (const neural::ChemicalSynapse& s : net.chemical)
    chemical.push_back({{"pre", name(s.pre)},
                        {"post", name(s.post)},
                        {"class", s.cls == neural::SynapseClass::excitatory ? "excitatory" : "inhibitory"},
                        {"nS", s.conductance_nS}});
  for (const neural::GapJunction& g : net.gap) gap.push_back({{"a", name(g.a)}, {"b", name(g.b)}, {"nS", g.conductance_nS}});
  for (const neural::NeuromuscularJunction& m : net.muscle)
    muscle.push_back({{"neuron", name(m.neuron)},
                      {"muscle", anatomy::muscle_names().at(static_cast<std::size_t>(m.muscle))},
                      {"weight", m.weight}});
  out << "{\n  \"lockworm_network\": " << kNetworkFormatVersion << ",\n  \"name\": " << ordered(c.name).dump()
      << ",\n  \"description\": " << ordered(description).dump() << ",\n  \"engine\": " << engine.dump() << ",\n";
  list("neurons", neurons, false);
  list("chemical", chemical, false);
  list("gap", gap, false);
  list("muscle", muscle, true);
  out << "}\n";
}

}  // namespace lockworm::scene
