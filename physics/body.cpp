#include "physics/body.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "physics/fem.hpp"

namespace lockworm::physics {

namespace {

Quadrant quadrant_of_angle(double phi) {
  const double d = std::cos(phi);
  const double l = std::sin(phi);
  constexpr double eps = 1e-9;
  if (std::abs(d) < eps || std::abs(l) < eps) return Quadrant::none;  // on a quadrant boundary: passive
  if (d > 0) return l > 0 ? Quadrant::dl : Quadrant::dr;
  return l > 0 ? Quadrant::vl : Quadrant::vr;
}

}  // namespace

MuscleMap make_muscle_map(int segments) {
  if (segments < 1) throw std::invalid_argument("muscle map needs at least one segment");
  MuscleMap map;
  map.segments = segments;
  for (int q = 0; q < 4; ++q) {
    auto& table = map.segment_muscles[static_cast<std::size_t>(q)];
    table.assign(static_cast<std::size_t>(segments), {});
    for (int s = 0; s < segments; ++s) {
      const double a = static_cast<double>(s) / segments;
      const double b = static_cast<double>(s + 1) / segments;
      for (int k = 1; k <= anatomy::kMusclePlaces; ++k) {
        const double overlap = std::min(b, k / 24.0) - std::max(a, (k - 1) / 24.0);
        if (overlap <= 1e-12) continue;
        const auto quadrant = static_cast<Quadrant>(q);
        const int muscle = anatomy::muscle_at(quadrant, std::min(k, anatomy::quadrant_muscle_count(quadrant)));
        auto& w = table[static_cast<std::size_t>(s)];
        if (!w.empty() && w.back().muscle == muscle)
          w.back().weight += overlap / (b - a);
        else
          w.push_back({muscle, overlap / (b - a)});
      }
    }
  }
  return map;
}

double MuscleMap::segment_theta(Quadrant q, int segment, const VecX& theta) const {
  double sum = 0.0;
  for (const Weight& w : segment_muscles[static_cast<std::size_t>(q)][static_cast<std::size_t>(segment)])
    sum += w.weight * theta[w.muscle];
  return sum;
}

double body_radius(const BodyParams& body, double u) {
  // sqrt(sin) rises steeply near the tips and is flat over mid-body, roughly
  // the width profile of an adult hermaphrodite.
  const double shape = std::sqrt(std::max(0.0, std::sin(std::numbers::pi * std::clamp(u, 0.0, 1.0))));
  const double f = body.end_radius_fraction;
  return body.radius * (f + (1.0 - f) * shape);
}

Geometry make_worm_geometry(const BodyParams& body) {
  const int rings = body.rings;
  const int n = body.nodes_per_ring;
  if (rings < 2 || n < 4) throw std::invalid_argument("worm geometry needs >= 2 rings and >= 4 nodes per ring");
  // Polygons with more than 4 sides get a centre node: the cross-section is
  // then split into quadrilaterals (centre, k, k+1, k+2) for the hexahedra,
  // and spokes keep the polygon rigid.
  const bool centre = n > 4;
  const int per_ring = n + (centre ? 1 : 0);

  Geometry g;
  g.surface_nodes_per_ring = n;
  g.rest_positions.resize(3 * rings * per_ring);
  g.rings.resize(static_cast<std::size_t>(rings));
  for (int r = 0; r < rings; ++r) {
    const double u = static_cast<double>(r) / (rings - 1);
    const double x = body.length * (0.5 - u);
    const double radius = body_radius(body, u);
    auto& ids = g.rings[static_cast<std::size_t>(r)];
    for (int k = 0; k < per_ring; ++k) {
      const int id = r * per_ring + k;
      ids.push_back(id);
      Vec3 p(x, 0.0, 0.0);
      if (k < n) {
        const double phi = (k + 0.5) * 2.0 * std::numbers::pi / n;
        p.y() = radius * std::sin(phi);  // left
        p.z() = radius * std::cos(phi);  // dorsal
      }
      g.rest_positions.segment<3>(3 * id) = p;
    }
  }

  auto add_spring = [&](int a, int b, SpringKind kind, Quadrant q, int segment) {
    const double len = (node(g.rest_positions, b) - node(g.rest_positions, a)).norm();
    g.springs.push_back({a, b, len, kind, q, segment});
  };
  for (int r = 0; r < rings; ++r) {
    const auto& ids = g.rings[static_cast<std::size_t>(r)];
    for (int k = 0; k < n; ++k) add_spring(ids[k], ids[(k + 1) % n], SpringKind::ring, Quadrant::none, -1);
    if (centre) {
      for (int k = 0; k < n; ++k) add_spring(ids[n], ids[k], SpringKind::ring, Quadrant::none, -1);
    } else {
      for (int k = 0; k < n / 2; ++k) add_spring(ids[k], ids[k + n / 2], SpringKind::ring, Quadrant::none, -1);
    }
  }
  for (int r = 0; r + 1 < rings; ++r) {
    const auto& a = g.rings[static_cast<std::size_t>(r)];
    const auto& b = g.rings[static_cast<std::size_t>(r + 1)];
    for (int k = 0; k < n; ++k) {
      const double phi = (k + 0.5) * 2.0 * std::numbers::pi / n;
      add_spring(a[k], b[k], SpringKind::longitudinal, quadrant_of_angle(phi), r);
    }
    if (centre) add_spring(a[n], b[n], SpringKind::longitudinal, Quadrant::none, r);
    // Hexahedra between the two rings.
    if (!centre) {
      g.hexes.push_back({a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]});
    } else {
      for (int k = 0; k < n; k += 2) {
        const int k1 = (k + 1) % n, k2 = (k + 2) % n;
        g.hexes.push_back({a[n], a[k], a[k1], a[k2], b[n], b[k], b[k1], b[k2]});
      }
    }
  }

  // Lumped mass: each hexahedron gives an eighth of its mass to each node.
  g.node_mass = VecX::Zero(rings * per_ring);
  for (const auto& h : g.hexes) {
    const HexElement e = make_hex_element(h, g.rest_positions);
    for (int id : e.nodes) g.node_mass[id] += body.density * e.rest_volume / 8.0;
  }
  return g;
}

VecX place_worm(const Geometry& g, const Pose& pose, double floor_height) {
  const Vec3 axis(std::cos(pose.heading), std::sin(pose.heading), 0.0);
  const Vec3 up(0.0, 0.0, 1.0);
  // The body frame (axis, left, dorsal) is right-handed: axis x left = dorsal.
  Vec3 left = up.cross(axis);
  Vec3 dorsal = up;
  if (pose.side == LyingSide::left) {
    left = -up;
    dorsal = up.cross(axis);
  } else if (pose.side == LyingSide::right) {
    left = up;
    dorsal = axis.cross(up);
  }
  Mat3 rot;
  rot.col(0) = axis;
  rot.col(1) = left;
  rot.col(2) = dorsal;
  const int nodes = static_cast<int>(g.rest_positions.size() / 3);
  VecX x(g.rest_positions.size());
  Vec3 centroid = Vec3::Zero();
  double lowest = 0.0;
  for (int i = 0; i < nodes; ++i) {
    const Vec3 p = rot * node(g.rest_positions, i);
    x.segment<3>(3 * i) = p;
    centroid += p / nodes;
    lowest = i == 0 ? p.z() : std::min(lowest, p.z());
  }
  const Vec3 shift(pose.x - centroid.x(), pose.y - centroid.y(), floor_height - lowest);
  for (int i = 0; i < nodes; ++i) x.segment<3>(3 * i) += shift;
  return x;
}

}  // namespace lockworm::physics
