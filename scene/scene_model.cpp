#include "scene/scene_model.hpp"

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "neural/connectome.hpp"
#include "neural/connectome_tables.hpp"
#include "neural/network.hpp"
#include "scene/network_file.hpp"
#include "scene/neuroml.hpp"
#include "scene/obstacles.hpp"
#include "hls/lw_host_port.hpp"
#include "physics/model.hpp"

namespace lockworm::scene {

namespace fs = std::filesystem;

neural::Circuit scene_circuit(const Scene& scene, const std::array<bool, neural::kSenseCount>& also) {
  const NeuralDriver& nd = scene.neural;
  neural::Circuit circuit;
  if (nd.network) {
    try {
      circuit = is_neuroml_file(*nd.network) ? import_neuroml(*nd.network).circuit : read_network_file(*nd.network);
    } catch (const SceneError& e) {
      throw SceneError(scene.source + ": driver.network: " + e.what());
    }
  } else if (nd.circuit == "connectome") {
    try {
      circuit = neural::connectome_circuit(neural::locate_connectome_tables(nd.connectome_dir).dir);
    } catch (const neural::ConnectomeError& e) {
      throw SceneError(scene.source + ": driver.circuit 'connectome': " + e.what());
    }
  } else {
    circuit = neural::motor_circuit();
  }
  try {
    neural::ablate(circuit, nd.ablate);
  } catch (const neural::NetworkError& e) {
    throw SceneError(scene.source + ": driver.ablate: " + e.what());
  }
  try {
    neural::override_neurons(circuit, scene.neuron_overrides);
  } catch (const neural::NetworkError& e) {
    throw SceneError(scene.source + ": neurons.overrides: " + e.what());
  }
  // No sensory channel without a stimulus that drives it: the neurons stay
  // (they are part of the circuit), their input is not computed.
  const auto driven = driven_senses(scene);
  std::erase_if(circuit.sensors, [&](const neural::SensoryNeuron& n) {
    const auto s = static_cast<std::size_t>(n.sense);
    return !driven[s] && !also[s];
  });
  return circuit;
}

std::array<bool, neural::kSenseCount> driven_senses(const Scene& scene) {
  std::array<bool, neural::kSenseCount> on{};
  for (const auto& stimulus : scene.stimuli)
    for (const neural::Sense s : stimulus->senses()) on[static_cast<std::size_t>(s)] = true;
  return on;
}

std::string check_scene(const Scene& scene) {
  const physics::Model model = physics::Model::worm(scene.physics);
  if (scene.neural.enabled) (void)scene_circuit(scene);
  std::ostringstream s;
  s << "ok (" << model.node_count() << " nodes, " << model.geometry().springs.size() << " springs, "
    << model.hexes().size() << " hexahedra, preset " << scene.physics.preset << ")";
  return s.str();
}

std::vector<std::string> scene_settings(std::vector<std::string> settings, const std::string& network_file,
                                        double duration_s) {
  if (!network_file.empty()) {
    settings.push_back("driver.circuit=network-file");
    settings.push_back("driver.network=" + nlohmann::json(fs::absolute(network_file).string()).dump());
  }
  if (duration_s > 0.0) settings.push_back("run.duration_s=" + nlohmann::json(duration_s).dump());  // exact round trip
  return settings;
}

std::vector<std::string> explain_scene(const Scene& scene) {
  const physics::ModelParams& p = scene.physics;
  const physics::Model model = physics::Model::worm(p);
  std::vector<std::string> out;
  const auto line = [&](const std::string& name, const std::ostringstream& detail) {
    out.push_back(name + ": " + detail.str());
  };
  std::ostringstream s;
  s << p.body.rings << " rings x " << p.body.nodes_per_ring << " nodes (" << model.node_count() << " nodes), "
    << model.geometry().springs.size() << " springs, preset " << p.preset;
  line("body", s);
  s.str("");
  if (p.fem == physics::FemMode::off) s << "none (worm.fem off)";
  else s << model.hexes().size() << " hexahedra, " << physics::to_string(p.fem) << ", E " << p.young_modulus << " Pa";
  line("internal pressure (FEM)", s);
  s.str("");
  s << (p.gravity.norm() > 0.0 ? "9.81 m/s^2" : "none");
  line("gravity", s);
  s.str("");
  if (p.floor) s << "Signorini/Coulomb complementarity, mu " << p.mu_along << " along, " << p.mu_across << " across";
  else s << "none (no floor)";
  line("floor contact", s);
  s.str("");
  for (const std::string& obstacle_line : explain_obstacles(p)) out.push_back(obstacle_line);
  if (p.drag_normal > 0.0 || p.drag_tangential > 0.0)
    s << "resistive force, normal " << p.drag_normal << " Pa s, tangential " << p.drag_tangential << " Pa s";
  else s << "none";
  line("drag", s);
  s.str("");
  s << physics::to_string(p.integrator) << ", dt " << p.dt << " s";
  line("integrator", s);
  s.str("");
  if (!scene.neural.enabled) {
    s << "sine (seed eq. 7), amplitude " << scene.driver.amplitude << ", period " << scene.driver.period << " s";
    line("driver", s);
    s.str("");
    s << "none";
    line("neural engine", s);
    return out;
  }
  const NeuralDriver& nd = scene.neural;
  const neural::Circuit circuit = scene_circuit(scene);
  const neural::CompiledNetwork compiled =
      neural::compile(circuit.network, nd.neural_dt, nd.engine_formats.value_or(hls::kDefaultFormats));
  const int entries = hls::entries_visited(*compiled.config);
  s << (nd.network ? "network file " + nd.network->string() + " ('" + circuit.name + "')" : nd.circuit) << " on " << nd.backend;
  if (nd.engine_formats) s << " at " << hls::format_name(*nd.engine_formats);
  s << ": " << circuit.network.neurons.size() << " neurons, " << entries
    << " connection entries, " << circuit.network.muscle_count << " muscles; " << hls::step_cycles(*compiled.config)
    << " engine cycles per neural step of " << nd.neural_dt << " s";
  line("neural engine", s);
  s.str("");
  if (nd.circuit == "connectome") {
    const neural::ConnectomeTables tables = neural::locate_connectome_tables(nd.connectome_dir);
    s << tables.dir.string() << " (" << tables.found_by << ")";
    line("connectome tables", s);
    s.str("");
  }
  if (nd.ablate.empty()) s << "none";
  for (std::size_t i = 0; i < nd.ablate.size(); ++i) s << (i ? ", " : "") << nd.ablate[i];
  s << " (" << circuit.network.neurons.size() << " neurons remain)";
  line("ablations", s);
  s.str("");
  s << circuit.proprioceptors.size() << " proprioceptive inputs";
  line("proprioception", s);
  s.str("");
  // One line per sense a stimulus drives, with the neurons that sense it.
  for (int k = 0; k < neural::kSenseCount; ++k) {
    const auto sense = static_cast<neural::Sense>(k);
    std::vector<std::string> names;
    for (const neural::SensoryNeuron& n : circuit.sensors)
      if (n.sense == sense) names.push_back(circuit.network.neurons[static_cast<std::size_t>(n.neuron)].name);
    if (names.empty()) continue;
    s << names.size() << (names.size() == 1 ? " neuron" : " neurons") << " (";
    for (std::size_t i = 0; i < names.size(); ++i) s << (i ? ", " : "") << names[i];
    s << ")";
    line(std::string("sense: ") + neural::to_string(sense), s);
    s.str("");
  }
  // How many of each registered kind, in registry order.
  std::string kinds;
  for (const stimuli::StimulusKind& k : stimuli::stimulus_kinds()) {
    const auto n = std::count_if(scene.stimuli.begin(), scene.stimuli.end(),
                                 [&](const auto& st) { return st->type() == k.type; });
    if (n > 0) kinds += (kinds.empty() ? "" : ", ") + std::to_string(n) + " " + k.type;
  }
  s << (kinds.empty() ? "none" : kinds);
  if (circuit.sensors.empty()) s << "; no sensory channel";
  line("stimuli", s);
  s.str("");
  const auto& command = nd.command > 0 ? circuit.forward_command : nd.command < 0 ? circuit.backward_command
                                                                                   : std::vector<int>{};
  if (command.empty()) s << "none";
  else s << command.size() << (command.size() == 1 ? " neuron" : " neurons") << " driven at " << nd.command_mV << " mV";
  line("command", s);
  return out;
}

}  // namespace lockworm::scene
