// The worm's mechanical structure (seed section 3.1): rings of nodes along the
// body joined by ring springs (keep the cross-section) and longitudinal
// springs in four muscle quadrants, with a hexahedron between consecutive
// rings for the internal-pressure FEM. Built in the body frame; a Pose places
// it on the plate.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "anatomy/muscles.hpp"
#include "physics/params.hpp"
#include "physics/types.hpp"

namespace lockworm::physics {

enum class SpringKind : std::uint8_t { ring, longitudinal };

// The muscle quadrants are the anatomy's (anatomy/muscles.hpp).
using anatomy::Quadrant;

struct Spring {
  int a = 0;
  int b = 0;
  double rest_length = 0.0;
  SpringKind kind = SpringKind::ring;
  Quadrant quadrant = Quadrant::none;  // longitudinal springs inside a quadrant are muscles
  int segment = -1;                    // ring interval (0 = head) for longitudinal springs
};

// Geometry in the reference configuration. Anything that is a set of nodes,
// springs and hexahedra can be simulated: the worm, or a test block.
struct Geometry {
  VecX rest_positions;                    // 3 x nodes
  VecX node_mass;                         // kg, one per node
  std::vector<Spring> springs;
  std::vector<std::array<int, 8>> hexes;  // trilinear node order (see fem.hpp)
  // Worm only (empty for other bodies): node ids of each ring, head first,
  // surface nodes then the centre node when there is one.
  std::vector<std::vector<int>> rings;
  int surface_nodes_per_ring = 0;
};

// Maps the 95 muscles onto the body segments of any resolution: muscle k of a
// quadrant spans body fraction [(k-1)/24, k/24]; a segment's activation is
// the overlap-weighted mean of the muscles it covers (MVL23 also covers the
// 24th ventral-left place, where MVL24 would be).
struct MuscleMap {
  struct Weight {
    int muscle = 0;
    double weight = 0.0;
  };
  int segments = 0;
  // [quadrant][segment] -> weights summing to 1
  std::array<std::vector<std::vector<Weight>>, 4> segment_muscles;
  double segment_theta(Quadrant q, int segment, const VecX& theta) const;
};

MuscleMap make_muscle_map(int segments);

// Radius of the ring at body fraction u in [0, 1] (0 = head): a smooth taper
// to end_radius_fraction at both tips.
double body_radius(const BodyParams& body, double u);

// The worm in the body frame: axis along +x with the head at +length/2, left
// along +y, dorsal along +z.
Geometry make_worm_geometry(const BodyParams& body);

// Where the worm starts: centroid position (floor-plane x, y; the body rests
// on the floor), heading (radians from +x, head direction) and lying side.
struct Pose {
  double x = 0.0;
  double y = 0.0;
  double heading = 0.0;
  LyingSide side = LyingSide::ventral;
};

// Rest positions placed at the pose, lowest node exactly on floor_height.
VecX place_worm(const Geometry& g, const Pose& pose, double floor_height);

}  // namespace lockworm::physics
