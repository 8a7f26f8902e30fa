#include "run/checkpoint.hpp"

#include <fstream>
#include <iterator>

#include "run/atomic_file.hpp"

namespace lockworm::run {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "lockworm-checkpoint";
// 2: the energy guard's scale in the body state. 3: the outputs stay in the
// staging folder the checkpoint names; it keeps their positions only; the
// stimuli's state by scene index and the encoder's adaptation by name.
// 4: the contact solve's complementarity residual, in the body state and the
// run's summary.
constexpr int kVersion = 5;  // 5: the touch neurons' habituation

nlohmann::json vec(const physics::VecX& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

physics::VecX vec_from(const nlohmann::json& j) {
  const auto values = j.get<std::vector<double>>();
  return Eigen::Map<const physics::VecX>(values.data(), static_cast<Eigen::Index>(values.size()));
}

}  // namespace

fs::path checkpoint_path(const fs::path& out_dir) {
  fs::path dir = out_dir;
  if (!dir.has_filename()) dir = dir.parent_path();  // "out/" names the folder out
  return dir.string() + ".checkpoint";
}

nlohmann::json to_json(const physics::State& s) {
  return {{"x", vec(s.x)},
          {"v", vec(s.v)},
          {"theta", vec(s.theta)},
          {"time", s.time},
          {"step", s.step},
          {"contact_nodes", s.contact_nodes},
          {"contact_surfaces", s.contact_surfaces},
          {"contact_impulse", vec(s.contact_impulse)},
          {"free_motion_guess", vec(s.free_motion_guess)},
          {"energy_scale", s.energy_scale},
          {"linear_iterations", s.linear_iterations},
          {"contact_sweeps", s.contact_sweeps},
          {"contact_converged", s.contact_converged},
          {"contact_residual", s.contact_residual}};
}

physics::State state_from_json(const nlohmann::json& j, int node_count, const std::string& what) {
  physics::State s;
  s.x = vec_from(j.at("x"));
  s.v = vec_from(j.at("v"));
  s.theta = vec_from(j.at("theta"));
  s.time = j.at("time").get<double>();
  s.step = j.at("step").get<std::int64_t>();
  s.contact_nodes = j.at("contact_nodes").get<std::vector<int>>();
  s.contact_surfaces = j.at("contact_surfaces").get<std::vector<int>>();
  s.contact_impulse = vec_from(j.at("contact_impulse"));
  s.free_motion_guess = vec_from(j.at("free_motion_guess"));
  s.energy_scale = j.at("energy_scale").get<double>();
  s.linear_iterations = j.at("linear_iterations").get<int>();
  s.contact_sweeps = j.at("contact_sweeps").get<int>();
  s.contact_converged = j.at("contact_converged").get<bool>();
  s.contact_residual = j.at("contact_residual").get<double>();
  const Eigen::Index dofs = 3 * static_cast<Eigen::Index>(node_count);
  if (s.x.size() != dofs || s.v.size() != dofs)
    throw CheckpointError(what + ": the body has " + std::to_string(s.x.size() / 3) + " nodes; the scene's has " +
                          std::to_string(node_count));
  if (s.contact_impulse.size() != 3 * static_cast<Eigen::Index>(s.contact_nodes.size()) ||
      s.contact_surfaces.size() != s.contact_nodes.size())
    throw CheckpointError(what + ": contact impulses or surfaces do not match the contact nodes");
  for (int n : s.contact_nodes)
    if (n < 0 || n >= node_count) throw CheckpointError(what + ": contact node " + std::to_string(n) + " out of range");
  return s;
}

nlohmann::json to_json(const bridge::LoopSnapshot& l) {
  nlohmann::json impulses = nlohmann::json::array();
  for (const auto& [neuron, mV] : l.impulses) impulses.push_back({neuron, mV});
  nlohmann::json j = {{"applied", vec(l.applied)},
          {"next", vec(l.next)},
          {"steps", l.steps},
          {"adaptation",
           {{"attractant_mM", l.adaptation.attractant_mM},
            {"temperature_C", l.adaptation.temperature_C},
            {"started", l.adaptation.started},
            {"touch_anterior", l.adaptation.touch_anterior},
            {"touch_posterior", l.adaptation.touch_posterior},
            {"touched_anterior", l.adaptation.touched_anterior},
            {"touched_posterior", l.adaptation.touched_posterior}}},
          {"impulses", impulses}};
  // Only mid-way through a physics step of several neural steps.
  if (l.interval_theta.size() > 0) j["interval_theta"] = vec(l.interval_theta);
  return j;
}

bridge::LoopSnapshot loop_from_json(const nlohmann::json& j) {
  bridge::LoopSnapshot l;
  l.applied = vec_from(j.at("applied"));
  l.next = vec_from(j.at("next"));
  l.steps = j.at("steps").get<std::int64_t>();
  const nlohmann::json& a = j.at("adaptation");
  l.adaptation = {a.at("attractant_mM").get<double>(),    a.at("temperature_C").get<double>(),
                  a.at("started").get<bool>(),           a.at("touch_anterior").get<double>(),
                  a.at("touch_posterior").get<double>(), a.at("touched_anterior").get<bool>(),
                  a.at("touched_posterior").get<bool>()};
  for (const nlohmann::json& p : j.at("impulses")) l.impulses.emplace_back(p.at(0).get<int>(), p.at(1).get<double>());
  if (j.contains("interval_theta")) l.interval_theta = vec_from(j.at("interval_theta"));
  return l;
}

nlohmann::json to_json(const engine::EngineSnapshot& e) {
  return {{"backend", e.backend}, {"reals", e.reals}, {"integers", e.integers}};
}

engine::EngineSnapshot engine_from_json(const nlohmann::json& j) {
  return {j.at("backend").get<std::string>(), j.at("reals").get<std::vector<double>>(),
          j.at("integers").get<std::vector<std::int64_t>>()};
}

void write_checkpoint_file(const fs::path& file, const nlohmann::json& checkpoint) {
  nlohmann::json doc = checkpoint;
  doc["format"] = kFormat;
  doc["version"] = kVersion;
  const std::vector<std::uint8_t> bytes = nlohmann::json::to_cbor(doc);
  // A reader, or a run killed at any moment, sees either the previous
  // checkpoint or the new one.
  write_file_atomically(file, {reinterpret_cast<const char*>(bytes.data()), bytes.size()});
}

fs::path checkpoint_outputs_path(const fs::path& out_dir) { return checkpoint_path(out_dir).string() + "-outputs"; }

nlohmann::json read_checkpoint_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw CheckpointError(file.string() + ": cannot open the checkpoint");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  nlohmann::json doc;
  try {
    // Even without exceptions asked for, the CBOR reader throws on a length
    // it cannot allocate (found by tests/fuzz/fuzz_checkpoint).
    doc = nlohmann::json::from_cbor(bytes, true, false);
  } catch (const nlohmann::json::exception&) {
    doc = nlohmann::json(nlohmann::json::value_t::discarded);
  }
  if (doc.is_discarded() || !doc.is_object() || !doc.contains("format") || !doc["format"].is_string() ||
      doc["format"].get<std::string>() != kFormat)
    throw CheckpointError(file.string() + ": not a lockworm checkpoint (written by lockworm run --checkpoint-every)");
  const nlohmann::json& v = doc["version"];
  if (!v.is_number_integer())
    throw CheckpointError(file.string() + ": checkpoint version " + v.dump() + " is not a whole number");
  const auto version = v.get<std::int64_t>();
  if (version != kVersion)
    throw CheckpointError(file.string() + ": checkpoint version " + std::to_string(version) +
                          " is not supported; this lockworm reads version " + std::to_string(kVersion) +
                          (version < kVersion ? " (finish that run with the lockworm that wrote it, or run the scene again)"
                                              : ""));
  return doc;
}

}  // namespace lockworm::run
