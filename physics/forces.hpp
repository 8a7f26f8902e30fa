// One assembly of every force and its Jacobians, shared by all integrators:
// passive biphasic springs, dashpots, active muscles, FEM pressure, gravity.
// (Contact is not a force here: it is solved as a complementarity problem
// after the free motion, see contact.hpp.)
#pragma once

#include <vector>

#include "physics/fem.hpp"
#include "physics/model.hpp"

namespace lockworm::physics {

struct ForceAssembly {
  VecX force;           // f(x, v)
  Triplets stiffness;   // K = -df/dx (positive semi-definite form)
  Triplets damping;     // D = -df/dv
};

// Activation of the muscle spring s, from theta (negative theta counts as 0:
// muscles only pull).
double spring_activation(const Model& model, const Spring& s, const VecX& theta);

// What potential_energy found of the hex elements at some x, in the model's
// element order: each one's Gauss-point frames (GaussFrames in fem.hpp)
// and its energy.
struct HexStates {
  std::vector<GaussFrames> frames;
  std::vector<double> energy;
};

// With `known`, the hex elements at x (as potential_energy found them there).
void assemble_forces(const Model& model, const VecX& x, const VecX& v, const VecX& theta, bool jacobians,
                     ForceAssembly& out, const HexStates* known = nullptr);

// Where assemble_forces_but_hexes puts the springs' and the drag's
// Jacobians: the damping blocks (D) and the springs' stiffness blocks (K)
// each to a sink of its own, and, for the implicit step, dt D + dt^2 K to
// `step`, one block per node pair of each spring (and per node of the
// drag) instead of two.
struct SpringJacobians {
  JacobianBlocks* damping = nullptr;
  JacobianBlocks* stiffness = nullptr;
  JacobianBlocks* step = nullptr;
  double dt = 0.0;  // for `step`
};

// assemble_forces in parts, for a caller that takes the Jacobians as blocks
// instead of triplets (the implicit stepper adds them straight into its
// system matrix). assemble_forces_but_hexes sets `force` to every force but
// the hex elements' and gives the springs' and the drag's Jacobians;
// assemble_hex_forces adds the hex elements' forces and stiffness blocks,
// which come last in every output. assemble_forces is the first and then
// the second, with triplets. With damping_forces false, `force` leaves out
// the dashpots' and the drag's forces, which are -D v exactly (each is
// linear in v, its axis held over the step): the implicit step needs only
// the rest (integrator.cpp).
void assemble_forces_but_hexes(const Model& model, const VecX& x, const VecX& v, const VecX& theta, VecX& force,
                               const SpringJacobians& jacobians, bool damping_forces = true);
void assemble_hex_forces(const Model& model, const VecX& x, VecX& force, JacobianBlocks* stiffness,
                         const HexStates* known = nullptr);

// Conservative energy (springs, active muscles, FEM, gravity) and kinetic
// energy. With `found`, the hex elements' rotations and energies at x are
// stored there; with `known` (what it found at this x), neither is
// computed again: the same energy to the bit.
double potential_energy(const Model& model, const VecX& x, const VecX& theta, const HexStates* known = nullptr,
                        HexStates* found = nullptr);
// The gravity part of potential_energy (its zero at z = 0).
double gravity_energy(const Model& model, const VecX& x);
// The energy the muscles hold at full activation (theta = 1) with every
// muscle at its rest length: the actuated body's own energy scale.
double muscle_energy_capacity(const Model& model);
double kinetic_energy(const Model& model, const VecX& v);

}  // namespace lockworm::physics
