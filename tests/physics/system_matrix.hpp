// The implicit step's matrix A = M + dt D + dt^2 K built straight from one
// force assembly's triplets: the tests' reference for the stepper's own
// assembly (integrator.cpp reuses A's pattern and adds into its values).
#pragma once

#include "physics/forces.hpp"
#include "physics/model.hpp"

namespace lockworm::physics::reference {

inline SparseMatrix system_matrix(const Model& m, const ForceAssembly& f, double dt) {
  const int dofs = 3 * m.node_count();
  Triplets t;
  for (int i = 0; i < dofs; ++i) t.emplace_back(i, i, m.mass()[i]);
  for (const Triplet& d : f.damping) t.emplace_back(d.row(), d.col(), dt * d.value());
  for (const Triplet& k : f.stiffness) t.emplace_back(k.row(), k.col(), dt * dt * k.value());
  SparseMatrix a(dofs, dofs);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

}  // namespace lockworm::physics::reference
