// Internal pressure of the body: finite elements on the hexahedra between
// consecutive rings (seed section 3.2.2). 8-node trilinear elements, 2x2x2
// Gauss quadrature, isotropic linear elasticity.
//
// Two material laws share one element:
//  - linear:       small-strain Hooke, psi = mu |eps|^2 + lambda/2 tr(eps)^2,
//                  eps = sym(F) - I. Cheap, but rotating an element creates
//                  spurious forces, so a bending worm stiffens.
//  - corotational: the same law measured in the rotated frame of each Gauss
//                  point (F = R S, polar decomposition), psi = mu |F - R|^2 +
//                  lambda/2 tr(S - I)^2. Rigid rotations cost nothing; at
//                  small strain it equals the linear law.
#pragma once

#include <array>

#include "physics/types.hpp"

namespace lockworm::physics {

enum class FemMode { off, linear, corotational };

struct Lame {
  double mu = 0.0;
  double lambda = 0.0;
  static Lame from_young_poisson(double young_modulus, double poisson_ratio);
};

struct HexElement {
  // Node ids in trilinear order: (xi, eta, zeta) signs
  // 0(---) 1(+--) 2(++-) 3(-+-) 4(--+) 5(+-+) 6(+++) 7(-++).
  std::array<int, 8> nodes{};
  // Gradient of each shape function with respect to the rest position, at
  // each Gauss point: grad_n[g].row(a) = dN_a/dX.
  std::array<Eigen::Matrix<double, 8, 3>, 8> grad_n{};
  // Quadrature weight times det(dX/dxi) at each Gauss point.
  std::array<double, 8> weight{};
  double rest_volume = 0.0;
};

// Builds an element from its rest positions. A mirrored node order (negative
// Jacobian) is repaired by swapping the two faces; a degenerate element throws
// std::invalid_argument.
HexElement make_hex_element(std::array<int, 8> nodes, const VecX& rest_positions);

// Each Gauss point's deformation gradient F and the rotation R of its polar
// decomposition F = R S, R being the corotational law's costly part. The
// energy can hand back what it found at x, so that the force and stiffness
// at the same x (the next implicit step starts where the last one's energy
// guard looked) reuse both; the numbers are the same as computing them
// again.
struct GaussFrames {
  std::array<Mat3, 8> F;
  std::array<Mat3, 8> R;
};

// With `known`, the corotational law uses those frames (they must be the
// ones at x); with `found`, it stores the frames it used there.
double hex_energy(const HexElement& e, FemMode mode, const Lame& lame, const VecX& x,
                  const GaussFrames* known = nullptr, GaussFrames* found = nullptr);

// f += -dE/dx for the element's nodes.
void hex_add_force(const HexElement& e, FemMode mode, const Lame& lame, const VecX& x, VecX& f);

// K += d2E/dx2. With exact = false the corotational law drops the derivative
// of the rotation (the classic corotational stiffness R K0 R^T per Gauss
// point: the Hessian of the law with each R frozen), which is symmetric
// positive semi-definite, equals the true Hessian at rest and under rigid
// rotation, and is what the implicit integrators use; exact = true is the
// true Hessian, which can be indefinite under compression. The linear law
// ignores `exact` (its Hessian is constant). Stiffness stays finite for
// inverted or flattened elements.
void hex_add_stiffness(const HexElement& e, FemMode mode, const Lame& lame, const VecX& x, bool exact,
                       Triplets& stiffness);

// hex_add_force then hex_add_stiffness, the same results for less work (the
// corotational law's polar decompositions are shared). With `known` (the
// frames at x, see hex_energy) and exact = false, none is computed.
void hex_add_force_and_stiffness(const HexElement& e, FemMode mode, const Lame& lame, const VecX& x, bool exact,
                                 VecX& f, Triplets& stiffness, const GaussFrames* known = nullptr);
// The same with the stiffness as blocks, in the order the triplets get them.
void hex_add_force_and_stiffness(const HexElement& e, FemMode mode, const Lame& lame, const VecX& x, bool exact,
                                 VecX& f, JacobianBlocks& stiffness, const GaussFrames* known = nullptr);

}  // namespace lockworm::physics
