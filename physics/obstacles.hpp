// Rigid obstacles the body collides with besides the floor: vertical
// cylinders (pillars, the posts of microfluidic "artificial dirt") and
// vertical walls (half-spaces). Both are infinitely tall, so only a node's
// horizontal position matters, and both are unilateral contacts for the same
// Signorini/Coulomb solver as the floor (contact.hpp).
//
// Nodes are points, as on the floor: a node touches a surface when its own
// position reaches it (the floor contact has no node radius either), so a
// gap is the node's signed distance to the surface.
#pragma once

#include <string>
#include <vector>

#include "physics/types.hpp"

namespace lockworm::physics {

enum class ObstacleKind { pillar, wall };

struct Obstacle {
  ObstacleKind kind = ObstacleKind::pillar;
  // Pillar: its axis. Wall: any point of its plane.
  double x = 0.0;  // m
  double y = 0.0;  // m
  double radius = 0.0;  // m, pillar only
  // Wall only: unit normal in the floor plane, pointing into the free side
  // (the body must stay where (p - point) . normal >= 0).
  double normal_x = 1.0;
  double normal_y = 0.0;
  double mu = 0.0;  // isotropic Coulomb friction of the body against it
};

Obstacle make_pillar(double x, double y, double radius, double mu);
// normal need not be unit length (it is normalised); it must not be zero.
Obstacle make_wall(double x, double y, double normal_x, double normal_y, double mu);

// A point's relation to an obstacle surface.
struct SurfaceDistance {
  double gap = 0.0;  // signed distance, negative inside the obstacle
  Vec3 normal;       // unit, horizontal, pointing out of the obstacle at the closest surface point
};

// Exact geometry: a pillar's gap is the horizontal distance to its axis minus
// its radius, normal radial (for a point on the axis itself, +x); a wall's gap
// is the distance along its normal.
SurfaceDistance surface_distance(const Obstacle& obstacle, const Vec3& point);

// Contact frame at a vertical surface with horizontal outward normal n:
// rows n, t1 = z x n (horizontal, along the surface), t2 = n x t1 = +z, the
// same right-handed (n, t1, t2 = n x t1) layout as floor_frame.
Mat3 obstacle_frame(const Vec3& normal);

// A lower bound of the gap of every point inside the horizontal box
// [lo, hi] (x, y of lo <= those of hi): the box's distance to the obstacle.
// Lets the contact stage skip obstacles far from the whole body.
double box_gap_lower_bound(const Obstacle& obstacle, const Vec3& lo, const Vec3& hi);

// Throws std::invalid_argument("obstacles[i].<field>: ...") for the first
// non-finite coordinate, radius <= 0, zero or non-unit wall normal, mu < 0.
void validate_obstacles(const std::vector<Obstacle>& obstacles);

const char* to_string(ObstacleKind k);

}  // namespace lockworm::physics
