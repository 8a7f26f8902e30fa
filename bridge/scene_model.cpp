#include "bridge/scene_model.hpp"

#include <filesystem>
#include <sstream>

#include "bridge/network.hpp"
#include "hls/lw_host_port.hpp"
#include "physics/model.hpp"

namespace lockworm::bridge {

namespace fs = std::filesystem;

neural::Circuit scene_circuit(const Scene& scene) {
  const NeuralDriver& nd = scene.neural;
  neural::Circuit circuit;
  if (nd.circuit == "connectome") {
    const fs::path tables = LOCKWORM_CONNECTOME_DIR;
    if (!fs::is_directory(tables))
      throw SceneError(scene.source + ": driver.circuit: 'connectome' needs the connectome tables, not found in " +
                       tables.string() + " (CMake cache variable LOCKWORM_CONNECTOME_DIR)");
    circuit = neural::connectome_circuit(tables);
  } else {
    circuit = neural::motor_circuit();
  }
  try {
    neural::ablate(circuit, nd.ablate);
  } catch (const neural::NetworkError& e) {
    throw SceneError(scene.source + ": driver.ablate: " + e.what());
  }
  return circuit;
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
  const neural::CompiledNetwork compiled = neural::compile(circuit.network, nd.neural_dt);
  const int entries = hls::entries_visited(*compiled.config);
  s << nd.circuit << " on " << nd.backend << ": " << circuit.network.neurons.size() << " neurons, " << entries
    << " connection entries, " << circuit.network.muscle_count << " muscles; " << hls::step_cycles(*compiled.config)
    << " engine cycles per neural step of " << nd.neural_dt << " s";
  line("neural engine", s);
  s.str("");
  if (nd.ablate.empty()) s << "none";
  for (std::size_t i = 0; i < nd.ablate.size(); ++i) s << (i ? ", " : "") << nd.ablate[i];
  s << " (" << circuit.network.neurons.size() << " neurons remain)";
  line("ablations", s);
  s.str("");
  s << circuit.proprioceptors.size() << " proprioceptive inputs";
  line("proprioception", s);
  s.str("");
  if (scene.touches.empty()) s << "none (no touch stimulus)";
  else s << circuit.touch.size() << " touch neurons, " << scene.touches.size() << " touch stimuli";
  line("touch", s);
  s.str("");
  const auto& command = nd.command > 0 ? circuit.forward_command : nd.command < 0 ? circuit.backward_command
                                                                                   : std::vector<int>{};
  if (command.empty()) s << "none";
  else s << command.size() << (command.size() == 1 ? " neuron" : " neurons") << " driven at " << nd.command_mV << " mV";
  line("command", s);
  return out;
}

}  // namespace lockworm::bridge
