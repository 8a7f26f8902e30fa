#include "physics/obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace lockworm::physics {

Obstacle make_pillar(double x, double y, double radius, double mu) {
  Obstacle o;
  o.kind = ObstacleKind::pillar;
  o.x = x;
  o.y = y;
  o.radius = radius;
  o.mu = mu;
  return o;
}

Obstacle make_wall(double x, double y, double normal_x, double normal_y, double mu) {
  const double length = std::hypot(normal_x, normal_y);
  if (!(length > 0.0) || !std::isfinite(length))
    throw std::invalid_argument("make_wall: the normal must be a non-zero, finite vector in the floor plane");
  Obstacle o;
  o.kind = ObstacleKind::wall;
  o.x = x;
  o.y = y;
  o.normal_x = normal_x / length;
  o.normal_y = normal_y / length;
  o.mu = mu;
  return o;
}

SurfaceDistance surface_distance(const Obstacle& o, const Vec3& point) {
  SurfaceDistance d;
  if (o.kind == ObstacleKind::wall) {
    d.normal = Vec3(o.normal_x, o.normal_y, 0.0);
    d.gap = (point.x() - o.x) * o.normal_x + (point.y() - o.y) * o.normal_y;
    return d;
  }
  const double dx = point.x() - o.x, dy = point.y() - o.y;
  const double r = std::hypot(dx, dy);
  // On the axis every horizontal direction is as short a way out as any
  // other; +x keeps the frame defined.
  d.normal = r > 0.0 ? Vec3(dx / r, dy / r, 0.0) : Vec3::UnitX();
  d.gap = r - o.radius;
  return d;
}

Mat3 obstacle_frame(const Vec3& normal) {
  Mat3 f;
  f.row(0) = normal;
  f.row(1) = Vec3::UnitZ().cross(normal);
  f.row(2) = Vec3::UnitZ();
  return f;
}

double box_gap_lower_bound(const Obstacle& o, const Vec3& lo, const Vec3& hi) {
  if (o.kind == ObstacleKind::wall) {
    // A linear function is smallest at a corner of the box.
    const double x = o.normal_x >= 0.0 ? lo.x() : hi.x();
    const double y = o.normal_y >= 0.0 ? lo.y() : hi.y();
    return (x - o.x) * o.normal_x + (y - o.y) * o.normal_y;
  }
  // Distance from the axis to the nearest point of the box.
  const double dx = std::max({lo.x() - o.x, 0.0, o.x - hi.x()});
  const double dy = std::max({lo.y() - o.y, 0.0, o.y - hi.y()});
  return std::hypot(dx, dy) - o.radius;
}

namespace {

[[noreturn]] void reject(std::size_t index, const char* field, double value, const char* allowed) {
  std::ostringstream msg;
  msg << "obstacles[" << index << "]." << field << ": " << value << " is out of range; allowed: " << allowed;
  throw std::invalid_argument(msg.str());
}

}  // namespace

void validate_obstacles(const std::vector<Obstacle>& obstacles) {
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    if (!std::isfinite(o.x)) reject(i, "x", o.x, "finite");
    if (!std::isfinite(o.y)) reject(i, "y", o.y, "finite");
    if (!std::isfinite(o.mu) || o.mu < 0.0) reject(i, "mu", o.mu, ">= 0");
    if (o.kind == ObstacleKind::pillar) {
      if (!std::isfinite(o.radius) || o.radius <= 0.0) reject(i, "radius", o.radius, "> 0 m");
    } else {
      const double length = std::hypot(o.normal_x, o.normal_y);
      // Unit length to round-off: the gap is a distance only then.
      if (!std::isfinite(length) || std::abs(length - 1.0) > 1e-12)
        reject(i, "normal", length, "a unit vector in the floor plane (|normal| = 1)");
    }
  }
}

const char* to_string(ObstacleKind k) {
  switch (k) {
    case ObstacleKind::pillar: return "pillar";
    case ObstacleKind::wall: return "wall";
  }
  return "?";
}

}  // namespace lockworm::physics
