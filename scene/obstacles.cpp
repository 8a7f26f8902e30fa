#include "scene/obstacles.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "physics/model.hpp"

namespace lockworm::scene {

namespace {

std::string text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// An obstacle's position and size have no sensible default: required.
double required_number(Reader& r, const std::string& key, double lo, double hi, const std::string& allowed,
                       const std::string& kind) {
  r.required(key, "a " + kind, allowed);
  return r.number(key, 0.0, lo, hi, allowed);
}

// A wall's normal: any non-zero direction.
std::array<double, 2> direction(Reader& r, const std::string& key) {
  const std::string allowed = "[nx, ny], finite, not both 0 (it need not be unit length)";
  const json& v = r.required(key, "a wall", allowed);
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    r.fail(r.key_path(key), "must be an array of two numbers; allowed: " + allowed);
  const std::array<double, 2> value{v[0].get<double>(), v[1].get<double>()};
  const double length = std::hypot(value[0], value[1]);
  if (!std::isfinite(value[0]) || !std::isfinite(value[1]) || !std::isfinite(length) || !(length > 0.0))
    r.fail(r.key_path(key), "[" + text(value[0]) + ", " + text(value[1]) + "] is not allowed; allowed: " + allowed);
  r.resolve(key, value);
  return value;
}

constexpr double kCoordinateLimitMm = 1e3;  // as worm.position_mm

physics::Obstacle read_obstacle(Reader& r) {
  const std::string allowed_types = "pillar, wall";
  r.required("type", "every obstacle", allowed_types);
  const std::string type = r.choice("type", "", {"pillar", "wall"});
  const std::string coordinate = "-1000..1000 mm";
  const double x = 1e-3 * required_number(r, "x_mm", -kCoordinateLimitMm, kCoordinateLimitMm, coordinate, type);
  const double y = 1e-3 * required_number(r, "y_mm", -kCoordinateLimitMm, kCoordinateLimitMm, coordinate, type);
  physics::Obstacle o;
  if (type == "pillar") {
    const double radius = 1e-3 * required_number(r, "radius_mm", 1e-3, 100.0, "0.001..100 mm", type);
    const double mu = r.number("mu", 0.0, 0.0, 10.0, "0..10");
    o = physics::make_pillar(x, y, radius, mu);
  } else {
    const auto normal = direction(r, "normal");
    const double mu = r.number("mu", 0.0, 0.0, 10.0, "0..10");
    o = physics::make_wall(x, y, normal[0], normal[1], mu);
  }
  r.finish();
  return o;
}

std::string obstacle_path(std::size_t i) { return "obstacles[" + std::to_string(i) + "]"; }

}  // namespace

std::vector<physics::Obstacle> parse_obstacles(const json* value, const std::string& file, json& resolved) {
  resolved = json::array();
  std::vector<physics::Obstacle> out;
  if (!value) return out;
  if (!value->is_array())
    throw SceneError(file + ": obstacles: must be an array of objects, each {\"type\": \"pillar\" or \"wall\", ...}");
  for (std::size_t i = 0; i < value->size(); ++i) {
    if (!(*value)[i].is_object())
      throw SceneError(file + ": " + obstacle_path(i) + ": must be a JSON object with a \"type\" (pillar or wall)");
    resolved.push_back(json::object());
    Reader r((*value)[i], obstacle_path(i), file, resolved.back());
    out.push_back(read_obstacle(r));
  }
  return out;
}

void check_start_clear_of_obstacles(const physics::ModelParams& params, const physics::Pose& pose,
                                    const std::string& file) {
  const std::vector<physics::Obstacle>& obstacles = params.obstacles;
  if (obstacles.empty()) return;
  const physics::Model model = physics::Model::worm(params);
  const physics::State start = model.initial_state(pose);
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    int deepest = -1;
    double depth = 0.0;
    for (int i = 0; i < model.node_count(); ++i) {
      const double gap = physics::surface_distance(obstacles[k], physics::node(start.x, i)).gap;
      if (gap < -depth) {
        depth = -gap;
        deepest = i;
      }
    }
    if (deepest >= 0)
      throw SceneError(file + ": " + obstacle_path(k) + ": the worm starts inside this " +
                       physics::to_string(obstacles[k].kind) + " (node " + std::to_string(deepest) + " is " +
                       text(1e3 * depth) + " mm inside); move it or the worm (worm.position_mm, worm.heading_deg)");
  }
}

std::vector<std::string> explain_obstacles(const physics::ModelParams& p) {
  std::vector<std::string> out;
  for (const physics::ObstacleKind kind : {physics::ObstacleKind::pillar, physics::ObstacleKind::wall}) {
    int count = 0;
    const double inf = std::numeric_limits<double>::infinity();
    double r_lo = inf, r_hi = 0.0, mu_lo = inf, mu_hi = 0.0;
    for (const physics::Obstacle& o : p.obstacles) {
      if (o.kind != kind) continue;
      ++count;
      r_lo = std::min(r_lo, o.radius);
      r_hi = std::max(r_hi, o.radius);
      mu_lo = std::min(mu_lo, o.mu);
      mu_hi = std::max(mu_hi, o.mu);
    }
    const auto range = [](double lo, double hi, double scale) {
      return lo == hi ? text(scale * lo) : text(scale * lo) + ".." + text(scale * hi);
    };
    std::ostringstream s;
    s << physics::to_string(kind) << "s: ";
    if (count == 0) {
      s << "none";
    } else {
      s << count << (kind == physics::ObstacleKind::pillar ? " vertical cylinders" : " vertical half-spaces");
      if (kind == physics::ObstacleKind::pillar) s << ", radius " << range(r_lo, r_hi, 1e3) << " mm";
      s << ", Signorini/Coulomb complementarity in the floor's solver, mu " << range(mu_lo, mu_hi, 1.0);
    }
    out.push_back(s.str());
  }
  return out;
}

}  // namespace lockworm::scene
