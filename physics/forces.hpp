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

// The Gauss points' rotations of every hex element of a model at some x, in
// the model's element order (GaussRotations in fem.hpp).
using HexRotations = std::vector<GaussRotations>;

// With `known`, the rotations at x (as potential_energy found them there).
void assemble_forces(const Model& model, const VecX& x, const VecX& v, const VecX& theta, bool jacobians,
                     ForceAssembly& out, const HexRotations* known = nullptr);

// assemble_forces in parts, for a caller that takes the Jacobians as blocks
// instead of triplets (the implicit stepper adds them straight into its
// system matrix). assemble_forces_but_hexes sets `force` to every force but
// the hex elements' and gives the springs' and the drag's damping blocks
// and (with `stiffness`) the springs' stiffness blocks; assemble_hex_forces
// adds the hex elements' forces and stiffness blocks, which come last in
// every output. add_stiffness_but_hexes gives the stiffness blocks of
// assemble_forces_but_hexes alone, for a caller that must take every
// damping block before any stiffness block. assemble_forces is the first
// and then the second, with triplets.
void assemble_forces_but_hexes(const Model& model, const VecX& x, const VecX& v, const VecX& theta, VecX& force,
                               JacobianBlocks* damping, JacobianBlocks* stiffness);
void add_stiffness_but_hexes(const Model& model, const VecX& x, const VecX& theta, JacobianBlocks& stiffness);
void assemble_hex_forces(const Model& model, const VecX& x, VecX& force, JacobianBlocks* stiffness,
                         const HexRotations* known = nullptr);

// Conservative energy (springs, active muscles, FEM, gravity) and kinetic
// energy. `known` and `found` as for hex_energy, for every element.
double potential_energy(const Model& model, const VecX& x, const VecX& theta, const HexRotations* known = nullptr,
                        HexRotations* found = nullptr);
// The gravity part of potential_energy (its zero at z = 0).
double gravity_energy(const Model& model, const VecX& x);
// The energy the muscles hold at full activation (theta = 1) with every
// muscle at its rest length: the actuated body's own energy scale.
double muscle_energy_capacity(const Model& model);
double kinetic_energy(const Model& model, const VecX& v);

}  // namespace lockworm::physics
