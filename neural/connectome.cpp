#include "neural/connectome.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "neural/csv.hpp"
#include "anatomy/muscles.hpp"

namespace lockworm::neural {
namespace {

namespace fs = std::filesystem;
using neural::CsvRecord;
using neural::CsvTable;

constexpr const char* kNeuronsFile = "neurons.csv";
constexpr const char* kVarshneyFile = "varshney2011_neuron_neuron.csv";
constexpr const char* kC302NeuronFile = "c302_neuron_neuron.csv";
constexpr const char* kC302MuscleFile = "c302_neuron_muscle.csv";

[[noreturn]] void fail(const CsvTable& table, const CsvRecord& record, const std::string& what) {
  throw ConnectomeError(table.where(record) + what);
}

CsvTable read_table(const fs::path& dir, const char* name) {
  try {
    return neural::read_csv(dir / name);
  } catch (const neural::CsvError& e) {
    throw ConnectomeError(e.what());
  }
}

std::vector<std::size_t> require_columns(const CsvTable& table, std::initializer_list<std::string_view> names) {
  try {
    return table.columns(names);
  } catch (const neural::CsvError& e) {
    throw ConnectomeError(e.what());
  }
}

int parse_count(const CsvTable& table, const CsvRecord& record, std::size_t col) {
  const std::string& text = record.fields[col];
  const std::string what = "column '" + table.header[col] + "' is '" + text + "'";
  int value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error == std::errc::result_out_of_range)
    fail(table, record,
         what + ", out of range; allowed: a whole number 0 .. " + std::to_string(std::numeric_limits<int>::max()));
  if (text.empty() || error != std::errc() || end != text.data() + text.size())
    fail(table, record, what + ", not a whole number; allowed: a whole number >= 0");
  if (value < 0) fail(table, record, what + ", negative; allowed: a whole number >= 0");
  return value;
}

enum class Link { chemical, electrical };

Link parse_link(const CsvTable& table, const CsvRecord& record, std::size_t col) {
  const std::string& text = record.fields[col];
  if (text == "chemical") return Link::chemical;
  if (text == "electrical") return Link::electrical;
  fail(table, record, "column '" + table.header[col] + "' is '" + text + "'; allowed: chemical, electrical");
}

bool is_gabaergic(std::string_view transmitter) { return transmitter.find("GABA") != std::string_view::npos; }

struct NeuronTable {
  std::vector<std::string> somatic;  // network order
  std::unordered_map<std::string, int> somatic_index;
  std::unordered_map<std::string, std::string> transmitter;  // every neuron, pharynx too
};

NeuronTable read_neurons(const fs::path& dir) {
  const CsvTable table = read_table(dir, kNeuronsFile);
  const auto cols = require_columns(table, {"neuron", "neurotransmitter", "system"});
  NeuronTable out;
  for (const CsvRecord& r : table.records) {
    const std::string& name = r.fields[cols[0]];
    const std::string& system = r.fields[cols[2]];
    if (name.empty()) fail(table, r, "column 'neuron' is empty; allowed: a cell name");
    if (system != "somatic" && system != "pharyngeal")
      fail(table, r, "column 'system' is '" + system + "'; allowed: somatic, pharyngeal");
    if (!out.transmitter.emplace(name, r.fields[cols[1]]).second)
      fail(table, r, "neuron '" + name + "' is listed twice; allowed: one row per neuron");
    if (system == "somatic") {
      out.somatic_index.emplace(name, static_cast<int>(out.somatic.size()));
      out.somatic.push_back(name);
    }
  }
  return out;
}

// The network index of a neuron named in a table that may only name somatic
// neurons.
int somatic_neuron(const NeuronTable& neurons, const CsvTable& table, const CsvRecord& record, std::size_t col) {
  const std::string& name = record.fields[col];
  if (const auto it = neurons.somatic_index.find(name); it != neurons.somatic_index.end()) return it->second;
  const std::string allowed =
      "; allowed: one of the " + std::to_string(neurons.somatic.size()) + " somatic neurons of " + kNeuronsFile;
  if (neurons.transmitter.contains(name))
    fail(table, record, "neuron '" + name + "' is pharyngeal (the network has no pharynx)" + allowed);
  fail(table, record, "unknown neuron '" + name + "' in column '" + table.header[col] + "'" + allowed);
}

void check_known_neuron(const NeuronTable& neurons, const CsvTable& table, const CsvRecord& record, std::size_t col) {
  const std::string& name = record.fields[col];
  if (!neurons.transmitter.contains(name))
    fail(table, record,
         "unknown neuron '" + name + "' in column '" + table.header[col] + "'; allowed: a neuron of " + kNeuronsFile);
}

// c302's transmitter per chemical (pre, post) pair: the synapse sign. The
// electrical rows are checked too, so that a broken file is never half-used.
std::map<std::pair<std::string, std::string>, std::string> read_c302_transmitters(const fs::path& dir,
                                                                                  const NeuronTable& neurons) {
  const CsvTable table = read_table(dir, kC302NeuronFile);
  const auto cols = require_columns(table, {"pre", "post", "type", "count", "neurotransmitter"});
  std::map<std::pair<std::string, std::string>, std::string> out;
  std::set<std::pair<std::string, std::string>> gap_pairs;
  for (const CsvRecord& r : table.records) {
    check_known_neuron(neurons, table, r, cols[0]);
    check_known_neuron(neurons, table, r, cols[1]);
    const Link link = parse_link(table, r, cols[2]);
    parse_count(table, r, cols[3]);
    std::pair key{r.fields[cols[0]], r.fields[cols[1]]};
    const bool fresh =
        link == Link::chemical ? out.emplace(key, r.fields[cols[4]]).second : gap_pairs.insert(key).second;
    if (!fresh)
      fail(table, r,
           "the " + r.fields[cols[2]] + " pair " + key.first + " -> " + key.second +
               " is listed twice; allowed: one row per ordered pair and type");
  }
  return out;
}

// Counts of one unordered pair, by direction (-1: that direction is not listed).
struct GapCounts {
  int low_to_high = -1;
  int high_to_low = -1;
};

void check_options(const ConnectomeOptions& options) {
  const auto check = [](double value, const char* name) {
    if (!std::isfinite(value) || value < 0.0)
      throw ConnectomeError(std::string("ConnectomeOptions::") + name + " = " + std::to_string(value) +
                            "; allowed: a finite value >= 0 (the sign comes from the transmitter)");
  };
  check(options.synapse_nS, "synapse_nS");
  check(options.gap_nS, "gap_nS");
  check(options.nmj_weight, "nmj_weight");
  const std::string tables = std::string(kNeuronsFile) + ", " + kVarshneyFile + ", " + kC302NeuronFile + ", " +
                             kC302MuscleFile + " (CMake cache variable LOCKWORM_CONNECTOME_DIR)";
  if (options.dir.empty()) throw ConnectomeError("ConnectomeOptions::dir is empty; allowed: the folder with " + tables);
  if (!fs::is_directory(options.dir))
    throw ConnectomeError(options.dir.string() + ": connectome folder not found; allowed: a folder with " + tables);
}

}  // namespace

Network load_connectome(const ConnectomeOptions& options, ConnectomeReport* report) {
  check_options(options);
  ConnectomeReport counts;
  Network net;
  net.muscle_count = anatomy::kMuscleCount;

  const NeuronTable neurons = read_neurons(options.dir);
  for (const std::string& name : neurons.somatic) {
    Neuron neuron = options.neuron_defaults;
    neuron.name = name;
    net.neurons.push_back(std::move(neuron));
  }
  counts.neurons = static_cast<int>(net.neurons.size());

  const auto c302_transmitter = read_c302_transmitters(options.dir, neurons);

  {
    const CsvTable table = read_table(options.dir, kVarshneyFile);
    const auto cols = require_columns(table, {"pre", "post", "type", "synapses"});
    std::set<std::pair<int, int>> chemical_seen;
    std::map<std::pair<int, int>, GapCounts> gaps;  // key (low, high) keeps the output sorted
    for (const CsvRecord& r : table.records) {
      const int pre = somatic_neuron(neurons, table, r, cols[0]);
      const int post = somatic_neuron(neurons, table, r, cols[1]);
      const Link link = parse_link(table, r, cols[2]);
      const int count = parse_count(table, r, cols[3]);
      const std::string pair_text = r.fields[cols[0]] + " -> " + r.fields[cols[1]];
      const std::string twice = " is listed twice; allowed: one row per ordered pair and type";

      if (link == Link::chemical) {
        if (!chemical_seen.insert({pre, post}).second) fail(table, r, "chemical pair " + pair_text + twice);
        if (count == 0) continue;
        std::string transmitter;
        if (const auto it = c302_transmitter.find({r.fields[cols[0]], r.fields[cols[1]]});
            it != c302_transmitter.end()) {
          transmitter = it->second;
        } else {
          transmitter = neurons.transmitter.at(r.fields[cols[0]]);
          ++counts.chemical_signs_from_neuron_table;
        }
        const SynapseClass cls = is_gabaergic(transmitter) ? SynapseClass::inhibitory : SynapseClass::excitatory;
        net.chemical.push_back({pre, post, cls, count * options.synapse_nS});
        ++counts.chemical_edges;
        counts.chemical_synapses += count;
        if (cls == SynapseClass::inhibitory) ++counts.inhibitory_edges;
      } else {
        GapCounts& pair = gaps[{std::min(pre, post), std::max(pre, post)}];
        int& slot = pre <= post ? pair.low_to_high : pair.high_to_low;
        if (slot >= 0) fail(table, r, "electrical pair " + pair_text + twice);
        slot = count;
      }
    }
    for (const auto& [pair, given] : gaps) {
      const int count = std::max(given.low_to_high, given.high_to_low);
      if (pair.first == pair.second) {
        ++counts.self_gap_pairs_dropped;
        continue;
      }
      if (given.low_to_high != given.high_to_low) ++counts.gap_pairs_asymmetric;
      if (count == 0) continue;
      net.gap.push_back({pair.first, pair.second, count * options.gap_nS});
      ++counts.gap_pairs;
      counts.gap_junctions += count;
    }
  }

  {
    const CsvTable table = read_table(options.dir, kC302MuscleFile);
    const auto cols = require_columns(table, {"neuron", "muscle", "count", "neurotransmitter"});
    std::set<std::pair<std::string, std::string>> seen;
    for (const CsvRecord& r : table.records) {
      const int neuron = somatic_neuron(neurons, table, r, cols[0]);
      const std::string& muscle_name = r.fields[cols[1]];
      const int count = parse_count(table, r, cols[2]);
      if (!seen.insert({r.fields[cols[0]], muscle_name}).second)
        fail(table, r,
             "pair " + r.fields[cols[0]] + " -> " + muscle_name +
                 " is listed twice; allowed: one row per neuron and muscle");
      const int muscle = anatomy::muscle_index(muscle_name);
      if (muscle < 0) {
        if (muscle_name == "MVULVA" || muscle_name == "MANAL") {
          ++counts.nmj_rows_skipped_non_body_wall;
          continue;
        }
        fail(table, r,
             "unknown muscle '" + muscle_name +
                 "'; allowed: a body-wall muscle MDL01..MDL24, MDR01..MDR24, MVL01..MVL23, MVR01..MVR24 (there is no "
                 "MVL24), or MVULVA, MANAL (not simulated, skipped)");
      }
      if (count == 0) continue;
      ++counts.nmj_rows;
      counts.nmj_synapses += count;
      const double sign = is_gabaergic(r.fields[cols[3]]) ? -1.0 : 1.0;
      net.muscle.push_back({neuron, muscle, sign * count * options.nmj_weight});
    }
  }

  if (report) *report = counts;
  return net;
}

}  // namespace lockworm::neural
