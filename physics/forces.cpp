#include "physics/forces.hpp"

#include <algorithm>
#include <optional>

#include "physics/springs.hpp"

namespace lockworm::physics {

namespace {

const BiphasicSpringParams& spring_params(const ModelParams& p, const Spring& s) {
  return s.kind == SpringKind::ring ? p.ring : p.muscle;
}

BiphasicLaw passive_law(const Model& m, const Spring& s) {
  const BiphasicSpringParams& sp = spring_params(m.params(), s);
  const double scale = m.spring_scale(s);
  return {scale * sp.k1, scale * sp.k2, s.rest_length, (1.0 + sp.threshold_strain) * s.rest_length};
}

bool is_muscle(const Spring& s) { return s.kind == SpringKind::longitudinal && s.quadrant != Quadrant::none; }

// A spring's dashpot at its muscle's activation (0 for a spring without a
// muscle): a muscle's grows with it (params.hpp, active_damping). theta is
// fixed over a step, so the dashpot stays linear in v and its Jacobian exact.
double damping_of(const Model& m, const Spring& s, double activation) {
  return m.spring_scale(s) * (spring_params(m.params(), s).damping + m.params().active_damping * activation);
}

BiphasicLaw muscle_law(const Model& m, const Spring& s, double activation) {
  return active_law(activation, m.spring_scale(s) * m.params().muscle.k1,
                    m.params().active_rest_fraction * s.rest_length);
}

// Resistive-force drag, lumped on the nodes: each ring carries the body length
// halfway to its neighbours, shared by its nodes. The axis t of a ring is taken
// from its neighbours' centres at the start of the step and held fixed over it,
// so the drag is linear in v and its Jacobian D is exact for the step. Without
// `force`, only D (to `damping`, and dt D to `step`).
void add_drag(const Model& model, const VecX& x, const VecX& v, VecX* force, const SpringJacobians& jacobians) {
  const ModelParams& p = model.params();
  const auto& rings = model.geometry().rings;
  const std::vector<Vec3> centres = ring_centres(model, x);
  const int last = static_cast<int>(rings.size()) - 1;
  const double spacing = p.body.length / last;
  for (int r = 0; r <= last; ++r) {
    const Vec3 axis = centres[static_cast<std::size_t>(std::max(0, r - 1))] -
                      centres[static_cast<std::size_t>(std::min(last, r + 1))];
    const Vec3 t = axis.norm() > 0.0 ? Vec3(axis.normalized()) : Vec3(Vec3::UnitX());
    const auto& ids = rings[static_cast<std::size_t>(r)];
    const double share = (r == 0 || r == last ? 0.5 : 1.0) * spacing / static_cast<double>(ids.size());
    const Mat3 along = t * t.transpose();
    const Mat3 d = share * (p.drag_tangential * along + p.drag_normal * (Mat3::Identity() - along));
    for (int id : ids) {
      if (force) force->segment<3>(3 * id) -= d * node(v, id);
      if (jacobians.damping) jacobians.damping->add(id, id, d);
      if (jacobians.step) jacobians.step->add(id, id, jacobians.dt * d);
    }
  }
}

// A spring's stiffness block: its passive law's plus, on a muscle, its
// active law's (even when the muscle is inactive, so that the sparsity
// pattern stays fixed).
Mat3 spring_stiffness_block(const Model& model, const Spring& s, const SpringAxis& axis,
                            const std::optional<BiphasicLaw>& active) {
  Mat3 h = spring_hessian_block(passive_law(model, s), axis, true);
  if (active) h += spring_hessian_block(*active, axis, true);
  return h;
}

}  // namespace

double spring_activation(const Model& model, const Spring& s, const VecX& theta) {
  if (!is_muscle(s) || s.segment < 0 || s.segment >= model.muscles().segments) return 0.0;
  return std::max(0.0, model.muscles().segment_theta(s.quadrant, s.segment, theta));
}

void assemble_forces(const Model& model, const VecX& x, const VecX& v, const VecX& theta, bool jacobians,
                     ForceAssembly& out, const HexStates* known) {
  out.stiffness.clear();
  out.damping.clear();
  TripletBlocks damping(out.damping), stiffness(out.stiffness);
  SpringJacobians springs;
  if (jacobians) {
    springs.damping = &damping;
    springs.stiffness = &stiffness;
  }
  assemble_forces_but_hexes(model, x, v, theta, out.force, springs);
  assemble_hex_forces(model, x, out.force, jacobians ? &stiffness : nullptr, known);
}

void assemble_forces_but_hexes(const Model& model, const VecX& x, const VecX& v, const VecX& theta, VecX& force,
                               const SpringJacobians& jacobians, bool damping_forces) {
  const ModelParams& p = model.params();
  const int n = model.node_count();
  force.setZero(3 * n);

  for (int i = 0; i < n; ++i) force.segment<3>(3 * i) += model.mass()[3 * i] * p.gravity;

  // One axis per spring serves its spring, its dashpot and its muscle.
  for (const Spring& s : model.geometry().springs) {
    const SpringAxis axis = spring_axis(x, s.a, s.b);
    const double activation = spring_activation(model, s, theta);
    const double c = damping_of(model, s, activation);
    add_two_node_force(force, s.a, s.b, spring_force_on_b(passive_law(model, s), axis));
    if (damping_forces) add_two_node_force(force, s.a, s.b, damper_force_on_b(c, axis, v, s.a, s.b));
    const std::optional<BiphasicLaw> active =
        is_muscle(s) ? std::optional<BiphasicLaw>(muscle_law(model, s, activation)) : std::nullopt;
    if (active) add_two_node_force(force, s.a, s.b, spring_force_on_b(*active, axis));
    if (jacobians.damping || jacobians.stiffness || jacobians.step) {
      const Mat3 d = damper_jacobian_block(c, axis);
      const Mat3 k = spring_stiffness_block(model, s, axis, active);
      if (jacobians.damping) jacobians.damping->add_pair(s.a, s.b, d);
      if (jacobians.stiffness) jacobians.stiffness->add_pair(s.a, s.b, k);
      if (jacobians.step) {
        const double dt = jacobians.dt;
        jacobians.step->add_pair(s.a, s.b, dt * d + (dt * dt) * k);
      }
    }
  }

  if (model.is_worm() && (p.drag_tangential > 0.0 || p.drag_normal > 0.0))
    add_drag(model, x, v, damping_forces ? &force : nullptr, jacobians);
}

void assemble_hex_forces(const Model& model, const VecX& x, VecX& force, JacobianBlocks* stiffness,
                         const HexStates* known) {
  const ModelParams& p = model.params();
  const std::vector<HexElement>& hexes = model.hexes();
  for (std::size_t k = 0; k < hexes.size(); ++k) {
    if (stiffness)
      hex_add_force_and_stiffness(hexes[k], p.fem, model.lame(), x, false, force, *stiffness,
                                  known ? &known->frames[k] : nullptr);
    else
      hex_add_force(hexes[k], p.fem, model.lame(), x, force);
  }
}

double gravity_energy(const Model& model, const VecX& x) {
  double e = 0.0;
  for (int i = 0; i < model.node_count(); ++i) e -= model.mass()[3 * i] * model.params().gravity.dot(node(x, i));
  return e;
}

double potential_energy(const Model& model, const VecX& x, const VecX& theta, const HexStates* known,
                        HexStates* found) {
  const ModelParams& p = model.params();
  double e = gravity_energy(model, x);
  for (const Spring& s : model.geometry().springs) {
    e += spring_energy(passive_law(model, s), x, s.a, s.b);
    if (is_muscle(s)) e += spring_energy(muscle_law(model, s, spring_activation(model, s, theta)), x, s.a, s.b);
  }
  const std::vector<HexElement>& hexes = model.hexes();
  if (found) {
    found->frames.resize(hexes.size());
    found->energy.resize(hexes.size());
  }
  for (std::size_t k = 0; k < hexes.size(); ++k) {
    const double hex =
        known ? known->energy[k]
              : hex_energy(hexes[k], p.fem, model.lame(), x, nullptr, found ? &found->frames[k] : nullptr);
    if (found) found->energy[k] = hex;
    e += hex;
  }
  return e;
}

double muscle_energy_capacity(const Model& model) {
  double e = 0.0;
  for (const Spring& s : model.geometry().springs)
    if (is_muscle(s)) e += muscle_law(model, s, 1.0).energy(s.rest_length);
  return e;
}

double kinetic_energy(const Model& model, const VecX& v) {
  return 0.5 * v.dot(model.mass().cwiseProduct(v));
}

}  // namespace lockworm::physics
