#include "scene/neuroml.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include <pugixml.hpp>

#include "anatomy/muscles.hpp"
#include "neural/connectome.hpp"
#include "scene/reader.hpp"

namespace lockworm::scene {

namespace fs = std::filesystem;

namespace {

// What one synapse or junction element defines, in the engine's units.
struct SynapseKind {
  enum { chemical, gap, silent } type = chemical;
  double conductance_nS = 0.0;
  bool excitatory = true;
  double erev_mV = 0.0;
  bool graded = false;
  double vth_mV = 0.0, delta_mV = 0.0;
};

// NeuroML2's NmlId (a letter or '_', then letters, digits and '_'): the
// ids that become neuron and circuit names.
bool is_nml_id(const std::string& id) {
  if (id.empty() || !(std::isalpha(static_cast<unsigned char>(id[0])) || id[0] == '_')) return false;
  for (const char ch : id)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_')) return false;
  return true;
}

// An attribute's text for a report line: bytes outside printable ASCII
// become '?', so a report (and the network file that records it) is text.
std::string printable(std::string text) {
  for (char& ch : text)
    if (static_cast<unsigned char>(ch) < 0x20 || static_cast<unsigned char>(ch) > 0x7e) ch = '?';
  return text;
}

struct Importer {
  std::string source;
  NeuromlImport result;
  std::map<std::string, neural::Neuron> cells;  // component id -> the neuron it maps to
  std::map<std::string, SynapseKind> synapses;
  std::map<std::string, std::set<std::string>> unmapped;  // what -> names
  std::map<std::string, std::vector<int>> populations;      // id -> neuron indices
  std::set<std::string> muscle_populations;
  // A conductance-based <cell> as read, its channels resolved once every
  // component (includes too) is known: which ionChannels are passive.
  struct CellDefinition {
    double area_um2 = 0.0;
    double capacitance_pF = 0.0;
    std::vector<std::tuple<std::string, double, double>> densities;  // ionChannel, nS per um2, erev mV
    std::optional<double> initial_mV;
  };
  std::map<std::string, CellDefinition> conductance_cells;
  std::set<std::string> passive_channels;

  [[noreturn]] void fail(const pugi::xml_node& node, const std::string& what) const {
    const std::string id = printable(node.attribute("id").value());
    throw SceneError(source + ": <" + printable(node.name()) + (id.empty() ? "" : " id=\"" + id + "\"") + ">: " + what);
  }

  // "0.49nS", "10 pS", "-35mV", "1.5 pF", "3ms": the number in `unit`'s
  // scale, from the SI prefixes this unit allows.
  double quantity(const pugi::xml_node& node, const char* attribute, const std::map<std::string, double>& units) const {
    const pugi::xml_attribute a = node.attribute(attribute);
    if (!a) fail(node, std::string("missing attribute ") + attribute);
    const std::string text = a.value();
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    std::string unit(end ? end : "");
    unit.erase(0, unit.find_first_not_of(' '));
    const auto it = units.find(unit);
    std::string allowed;
    for (const auto& [u, scale] : units) allowed += (allowed.empty() ? "" : ", ") + u;
    if (end == text.c_str() || !std::isfinite(value) || it == units.end())
      fail(node, std::string(attribute) + "=\"" + text + "\" is not a number with a unit; allowed units: " + allowed);
    return value * it->second;
  }
  double conductance(const pugi::xml_node& n, const char* a) const {
    return quantity(n, a, {{"S", 1e9}, {"mS", 1e6}, {"uS", 1e3}, {"nS", 1.0}, {"pS", 1e-3}});
  }
  double voltage(const pugi::xml_node& n, const char* a) const { return quantity(n, a, {{"V", 1e3}, {"mV", 1.0}}); }
  double capacitance(const pugi::xml_node& n, const char* a) const {
    return quantity(n, a, {{"F", 1e12}, {"uF", 1e6}, {"nF", 1e3}, {"pF", 1.0}});
  }
  double time(const pugi::xml_node& n, const char* a) const { return quantity(n, a, {{"s", 1.0}, {"ms", 1e-3}}); }
  double rate(const pugi::xml_node& n, const char* a) const {  // per second
    return quantity(n, a, {{"per_s", 1.0}, {"per_ms", 1e3}, {"Hz", 1.0}});
  }
  double per_voltage(const pugi::xml_node& n, const char* a) const {  // per mV
    return quantity(n, a, {{"per_V", 1e-3}, {"per_mV", 1.0}});
  }
  double weight(const pugi::xml_node& n) const {
    const pugi::xml_attribute w = n.attribute("weight");
    if (!w) return 1.0;
    char* end = nullptr;
    const double v = std::strtod(w.value(), &end);
    if (end == w.value() || *end != '\0' || !std::isfinite(v)) fail(n, std::string("weight=\"") + w.value() + "\" is not a number");
    return v;
  }

  // Cells, synapses and junctions, from the document and its includes.
  void read_components(const pugi::xml_node& root, const fs::path& folder, int depth) {
    for (const pugi::xml_node& e : root.children()) {
      const std::string kind = e.name();
      const std::string id = e.attribute("id").value();
      if (kind == "include") {
        const fs::path file = folder / e.attribute("href").value();
        pugi::xml_document doc;
        if (depth < 4 && fs::is_regular_file(file) && doc.load_file(file.c_str())) {
          read_components(doc.child("neuroml"), file.parent_path(), depth + 1);
        } else {
          unmapped["includes not read (absent or not NeuroML2): their cells and synapses are unknown"].insert(
              e.attribute("href").value());
        }
      } else if (kind == "iafCell" || kind == "iafRefCell" || kind == "iafTauCell" || kind == "iafTauRefCell") {
        neural::Neuron n;
        n.rest_mV = voltage(e, "leakReversal");
        if (kind == "iafTauCell" || kind == "iafTauRefCell") {
          n.leak_nS = n.capacitance_pF / (1e3 * time(e, "tau"));  // tau = C / gL with the default C
        } else {
          n.capacitance_pF = capacitance(e, "C");
          n.leak_nS = conductance(e, "leakConductance");
        }
        cells[id] = n;
        unmapped["spike threshold and reset of integrate-and-fire cells (the engine's neurons are graded)"].insert(id);
      } else if (const bool graded = kind == "gradedSynapse";
                 graded || kind == "expOneSynapse" || kind == "expTwoSynapse" || kind == "alphaSynapse" ||
                 kind == "expThreeSynapse") {
        // A chemical synapse: graded, or an event synapse taken as graded.
        SynapseKind s;
        s.conductance_nS = conductance(e, graded ? "conductance" : "gbase");
        s.erev_mV = voltage(e, "erev");
        s.graded = graded;
        if (graded) {
          s.vth_mV = voltage(e, "Vth");
          s.delta_mV = voltage(e, "delta");
        }
        synapses[id] = s;
        if (!graded) unmapped["event synapses' time course (mapped as graded synapses of gbase)"].insert(id);
        else if (e.attribute("k")) unmapped["graded synapses' rate k (the engine's transmission is instantaneous)"].insert(id);
      } else if (kind == "gradedSynapse2") {
        // c302's graded synapse after Kunert et al. 2017 (its parameter set
        // C2): i = g s (erev - v), ds/dt = ar phi (1 - s) - ad s, with
        // phi = 1 / (1 + exp(beta (vth - v_pre))). Its steady state is exactly
        // a scaled logistic of v_pre, s = smax / (1 + exp(beta (vth' - v_pre)))
        // with smax = ar / (ar + ad) and vth' = vth + ln(ad / (ar + ad)) / beta,
        // which is the engine's instantaneous graded synapse: conductance
        // g smax, sigmoid half vth', slope 1 / beta. Only the time course
        // (the rate ar phi + ad) is lost, and reported.
        const double ar = rate(e, "ar"), ad = rate(e, "ad"), beta = per_voltage(e, "beta");
        if (!(ar > 0.0) || !(ad > 0.0) || !(beta > 0.0)) fail(e, "ar, ad and beta must be > 0");
        SynapseKind s;
        s.conductance_nS = conductance(e, "conductance") * ar / (ar + ad);
        s.erev_mV = voltage(e, "erev");
        s.graded = true;
        s.vth_mV = voltage(e, "vth") + std::log(ad / (ar + ad)) / beta;
        s.delta_mV = 1.0 / beta;
        synapses[id] = s;
        unmapped["gradedSynapse2 time course ar, ad (transmitted at its steady state, conductance x ar / (ar + ad))"]
            .insert(id);
      } else if (kind == "cell") {
        conductance_cells[id] = read_cell(e);
      } else if (kind == "ionChannelPassive" || (kind == "ionChannel" && std::string(e.attribute("type").value()) ==
                                                                           "ionChannelPassive")) {
        passive_channels.insert(id);
      } else if (kind == "ionChannel" || kind == "ionChannelHH") {
        // Resolved per cell (the active ones are reported with their cell).
      } else if (kind == "gapJunction") {
        SynapseKind s;
        s.type = SynapseKind::gap;
        s.conductance_nS = conductance(e, "conductance");
        synapses[id] = s;
      } else if (kind == "silentSynapse") {
        SynapseKind s;
        s.type = SynapseKind::silent;
        synapses[id] = s;
      } else if (kind != "network" && kind != "notes" && !id.empty()) {
        unmapped["elements of other types (cells without a mapping get the default neuron)"].insert(kind + " " + id);
      }
    }
  }

  // A <cell>'s passive membrane: its surface from the morphology (a segment
  // whose ends coincide is a sphere of its diameter, NeuroML2's convention
  // for a soma; any other is the frustum's side; a segment without
  // <proximal> starts at its parent's <distal>), its specific capacitance
  // and its channel densities, all per area.
  CellDefinition read_cell(const pugi::xml_node& cell) const {
    CellDefinition d;
    std::map<std::string, pugi::xml_node> distal;  // segment id -> its distal point
    const pugi::xml_node morphology = cell.child("morphology");
    for (const pugi::xml_node& seg : morphology.children("segment")) {
      const pugi::xml_node b = seg.child("distal");
      pugi::xml_node a = seg.child("proximal");
      if (!b) fail(seg, "a segment needs <distal>");
      if (!a) {
        const auto it = distal.find(seg.child("parent").attribute("segment").value());
        if (it == distal.end()) fail(seg, "no <proximal> and no earlier parent segment to start from");
        a = it->second;
      }
      distal[seg.attribute("id").value()] = b;
      const auto number = [&](const pugi::xml_node& point, const char* attribute) {
        const pugi::xml_attribute v = point.attribute(attribute);
        char* end = nullptr;
        const double x = std::strtod(v.value(), &end);
        if (!v || end == v.value() || *end != '\0' || !std::isfinite(x))
          fail(seg, std::string("<") + point.name() + "> " + attribute + "=\"" + printable(v.value()) +
                        "\" is not a number (um)");
        return x;
      };
      const double ra = number(a, "diameter") / 2, rb = number(b, "diameter") / 2;
      const double length = std::hypot(number(b, "x") - number(a, "x"), number(b, "y") - number(a, "y"),
                                        number(b, "z") - number(a, "z"));
      if (ra < 0.0 || rb < 0.0) fail(seg, "a diameter must be >= 0");
      d.area_um2 += length == 0.0 && ra == rb ? 4.0 * std::numbers::pi * ra * ra
                                              : std::numbers::pi * (ra + rb) * std::hypot(ra - rb, length);
    }
    if (!(d.area_um2 > 0.0)) fail(cell, "no membrane area: a cell needs a <morphology> with segments of diameter > 0");
    const pugi::xml_node membrane = cell.child("biophysicalProperties").child("membraneProperties");
    const pugi::xml_node cm = membrane.child("specificCapacitance");
    if (!cm) fail(cell, "no <specificCapacitance> in its membraneProperties");
    d.capacitance_pF = d.area_um2 * quantity(cm, "value", {{"uF_per_cm2", 0.01}, {"F_per_m2", 1.0}});
    for (const pugi::xml_node& ch : membrane.children("channelDensity"))
      d.densities.emplace_back(ch.attribute("ionChannel").value(),
                               quantity(ch, "condDensity", {{"mS_per_cm2", 0.01}, {"S_per_m2", 1e-3}, {"S_per_cm2", 10.0}}),
                               voltage(ch, "erev"));
    if (const pugi::xml_node v0 = membrane.child("initMembPotential")) d.initial_mV = voltage(v0, "value");
    return d;
  }

  // Each conductance-based cell becomes a graded neuron of its capacitance,
  // with the passive channels as its leak (their reversal, conductance-
  // weighted, as its rest); the voltage-gated channels are reported.
  void settle_cells() {
    for (const auto& [id, d] : conductance_cells) {
      neural::Neuron n;
      n.capacitance_pF = d.capacitance_pF;
      double g = 0.0, g_erev = 0.0;
      for (const auto& [channel, density, erev] : d.densities) {
        if (passive_channels.count(channel)) {
          g += density * d.area_um2;
          g_erev += density * d.area_um2 * erev;
        } else {
          unmapped["voltage-gated channels of conductance-based cells (the engine's neurons are passive)"].insert(
              id + ":" + channel);
        }
      }
      if (g > 0.0) {
        n.leak_nS = g;
        n.rest_mV = g_erev / g;
      } else {
        unmapped["conductance-based cells without a passive channel (the default leak and rest are used)"].insert(id);
      }
      if (d.initial_mV) n.initial_mV = *d.initial_mV;
      cells[id] = n;
    }
  }

  void read_populations(const pugi::xml_node& network) {
    neural::Network& net = result.circuit.network;
    for (const pugi::xml_node& p : network.children("population")) {
      const std::string id = p.attribute("id").value();
      if (!is_nml_id(id)) fail(p, "id=\"" + printable(id) + "\" is not a NeuroML2 id; allowed: a letter or _, then letters, digits and _");
      if (populations.count(id) || muscle_populations.count(id)) fail(p, "a second population of this id");
      if (anatomy::muscle_index(id) >= 0) {
        muscle_populations.insert(id);
        continue;
      }
      const std::string component = p.attribute("component").value();
      neural::Neuron proto;
      if (const auto it = cells.find(component); it != cells.end()) proto = it->second;
      else unmapped["cell types without a mapping (these populations get the default neuron)"].insert(component);
      int count = 0;
      for ([[maybe_unused]] const pugi::xml_node& i : p.children("instance")) ++count;
      if (count == 0) count = p.attribute("size") ? p.attribute("size").as_int(-1) : 1;
      if (count < 1 || count > 100000) fail(p, "size must be 1..100000");
      for (int k = 0; k < count; ++k) {
        neural::Neuron n = proto;
        n.name = count == 1 ? id : id + "_" + std::to_string(k);
        if (net.find(n.name) >= 0) fail(p, "neuron name " + n.name + " is taken by another population");
        populations[id].push_back(static_cast<int>(net.neurons.size()));
        net.neurons.push_back(n);
      }
    }
  }

  // "../ADAL/0/GenericNeuronCell", "../ADAL/0/", "../ADAL[0]": population and index.
  std::pair<std::string, int> cell_ref(const pugi::xml_node& c, const char* attribute, const char* id_attribute,
                                       const char* population_attribute, const pugi::xml_node& projection) const {
    std::string ref = c.attribute(attribute).value();
    if (ref.empty()) ref = c.attribute(id_attribute).value();
    if (ref.empty()) fail(c, std::string("missing attribute ") + attribute);
    if (ref.rfind("../", 0) == 0) ref = ref.substr(3);
    std::string population, index = "0";
    if (const auto b = ref.find('['); b != std::string::npos) {
      population = ref.substr(0, b);
      index = ref.substr(b + 1, ref.find(']') - b - 1);
    } else {
      const auto slash = ref.find('/');
      population = ref.substr(0, slash);
      if (slash != std::string::npos) {
        const auto next = ref.find('/', slash + 1);
        index = ref.substr(slash + 1, next == std::string::npos ? std::string::npos : next - slash - 1);
      }
    }
    if (population.empty()) population = projection.attribute(population_attribute).value();
    char* end = nullptr;
    const long i = std::strtol(index.c_str(), &end, 10);
    if (index.empty() || *end != '\0' || i < 0 || i > 100000) fail(c, std::string(attribute) + "=\"" + ref + "\" has no cell index");
    return {population, static_cast<int>(i)};
  }

  int neuron_at(const pugi::xml_node& c, const std::pair<std::string, int>& ref) const {
    const auto it = populations.find(ref.first);
    if (it == populations.end() || ref.second >= static_cast<int>(it->second.size()))
      fail(c, "refers to cell " + std::to_string(ref.second) + " of population '" + ref.first +
                  "', which the network does not have (its populations are the neurons and body-wall muscles)");
    return it->second[static_cast<std::size_t>(ref.second)];
  }

  const SynapseKind& synapse(const pugi::xml_node& c, const std::string& id) const {
    const auto it = synapses.find(id);
    if (it == synapses.end())
      fail(c, "synapse '" + id + "' is not defined (allowed: a gradedSynapse, c302's gradedSynapse2, gapJunction, silentSynapse or event synapse of the document)");
    return it->second;
  }

  void connect(const pugi::xml_node& c, const pugi::xml_node& projection, const SynapseKind& s) {
    neural::Network& net = result.circuit.network;
    const auto pre = cell_ref(c, "preCell", "preCellId", "presynapticPopulation", projection);
    const auto post = cell_ref(c, "postCell", "postCellId", "postsynapticPopulation", projection);
    const double w = weight(c);
    if (w < 0.0) fail(c, "a negative weight; allowed: >= 0 (the sign comes from the synapse's erev)");
    if (s.type == SynapseKind::silent) return;
    if (muscle_populations.count(post.first)) {
      if (s.type == SynapseKind::gap) {
        unmapped["gap junctions onto muscles"].insert(std::string(projection.attribute("id").value()));
        return;
      }
      net.muscle.push_back({neuron_at(c, pre), anatomy::muscle_index(post.first),
                            (s.excitatory ? 1.0 : -1.0) * w * neural::ConnectomeOptions{}.nmj_weight});
      return;
    }
    if (muscle_populations.count(pre.first)) {
      unmapped["connections from muscles"].insert(std::string(projection.attribute("id").value()));
      return;
    }
    const int a = neuron_at(c, pre), b = neuron_at(c, post);
    if (s.type == SynapseKind::gap) {
      if (a != b) net.gap.push_back({a, b, s.conductance_nS * w});
      return;
    }
    net.chemical.push_back({a, b, s.excitatory ? neural::SynapseClass::excitatory : neural::SynapseClass::inhibitory,
                            s.conductance_nS * w});
  }

  void read_projections(const pugi::xml_node& network) {
    for (const pugi::xml_node& p : network.children()) {
      const std::string kind = p.name();
      if (kind == "electricalProjection") {
        for (const pugi::xml_node& c : p.children()) {
          const std::string k = c.name();
          if (k.rfind("electricalConnection", 0) != 0) continue;
          const SynapseKind& s = synapse(c, c.attribute("synapse").value());
          if (s.type != SynapseKind::gap) fail(c, "an electrical connection needs a gapJunction synapse");
          connect(c, p, s);
        }
      } else if (kind == "continuousProjection") {
        for (const pugi::xml_node& c : p.children()) {
          const std::string k = c.name();
          if (k.rfind("continuousConnection", 0) != 0) continue;
          // The pre side is usually silent; the synapse is the one that is not.
          const SynapseKind& post = synapse(c, c.attribute("postComponent").value());
          const SynapseKind& pre = synapse(c, c.attribute("preComponent").value());
          connect(c, p, post.type != SynapseKind::silent ? post : pre);
        }
      } else if (kind == "projection") {
        const SynapseKind& s = synapse(p, p.attribute("synapse").value());
        for (const pugi::xml_node& c : p.children()) {
          const std::string k = c.name();
          if (k == "connection" || k == "connectionWD") connect(c, p, s);
        }
      } else if (kind == "inputList" || kind == "explicitInput") {
        unmapped["inputs (lockworm's stimuli drive the neurons instead)"].insert(p.attribute("id").value());
      }
    }
  }

  // Network-wide constants from the synapses actually used.
  void settle_engine() {
    neural::Network& net = result.circuit.network;
    bool have_exc = false, have_inh = false, have_sigmoid = false;
    for (auto& [id, s] : synapses) {
      if (s.type != SynapseKind::chemical) continue;
      s.excitatory = s.erev_mV >= -35.0;  // between the engine's 0 and -70 mV
      double& erev = s.excitatory ? net.excitatory_reversal_mV : net.inhibitory_reversal_mV;
      bool& have = s.excitatory ? have_exc : have_inh;
      if (!have) erev = s.erev_mV, have = true;
      else if (erev != s.erev_mV)
        unmapped["synapses whose erev differs from their class's first (the first is used)"].insert(id);
      if (s.graded) {
        if (!have_sigmoid) {
          net.sigmoid_half_mV = s.vth_mV;
          net.sigmoid_slope_mV = s.delta_mV;
          have_sigmoid = true;
        } else if (net.sigmoid_half_mV != s.vth_mV || net.sigmoid_slope_mV != s.delta_mV) {
          unmapped["graded synapses whose Vth or delta differs from the first's (the engine has one sigmoid)"].insert(id);
        }
      }
    }
    if (!(net.sigmoid_slope_mV > 0.0)) throw SceneError(source + ": a gradedSynapse's delta must be > 0");
  }
};

}  // namespace

bool is_neuroml_file(const fs::path& file) {
  const std::string ext = file.extension().string();
  return ext == ".nml" || ext == ".xml";
}

NeuromlImport import_neuroml_text(const std::string& document, const std::string& source) {
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_buffer(document.data(), document.size());
  if (!parsed)
    throw SceneError(source + ": not valid XML at byte " + std::to_string(parsed.offset) + ": " + parsed.description());
  const pugi::xml_node root = doc.child("neuroml");
  if (!root) throw SceneError(source + ": no <neuroml> root element; allowed: a NeuroML2 document");
  Importer im;
  im.source = source;
  im.read_components(root, fs::path(source).parent_path(), 0);
  im.settle_cells();
  std::vector<pugi::xml_node> networks;
  for (const pugi::xml_node& n : root.children("network")) networks.push_back(n);
  if (networks.size() != 1)
    throw SceneError(source + ": " + std::to_string(networks.size()) + " <network> elements; allowed: exactly one");
  neural::Circuit& c = im.result.circuit;
  c.name = networks[0].attribute("id").value();
  if (c.name.empty()) c.name = "neuroml";
  if (!is_nml_id(c.name))
    throw SceneError(source + ": <network id=\"" + printable(c.name) +
                     "\">: not a NeuroML2 id; allowed: a letter or _, then letters, digits and _");
  c.network.muscle_count = anatomy::kMuscleCount;
  im.settle_engine();
  im.read_populations(networks[0]);
  im.read_projections(networks[0]);
  neural::assign_named_roles(c);
  im.unmapped["proprioception (NeuroML2 does not describe it; add proprioceptors in a lockworm network file)"].insert(
      "all neurons");
  for (const auto& [what, names] : im.unmapped) {
    std::string line = what + ": ";
    std::size_t k = 0;
    for (const std::string& raw : names) {
      const std::string n = printable(raw);
      if (k == 12) {
        line += ", and " + std::to_string(names.size() - 12) + " more";
        break;
      }
      line += (k++ ? ", " : "") + n;
    }
    im.result.unmapped.push_back(line);
  }
  return im.result;
}

NeuromlImport import_neuroml(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw SceneError(file.string() + ": cannot open the NeuroML2 file");
  std::ostringstream text;
  text << in.rdbuf();
  return import_neuroml_text(text.str(), file.string());
}

}  // namespace lockworm::scene
