#include "scene/obstacles.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "physics/model.hpp"

namespace lockworm::scene {

namespace {

using nlohmann::json;

std::string text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// One element of the array. Keys are checked as scene.cpp's reader checks
// them; unlike other scene keys, an obstacle's position and size have no
// sensible default and are required.
class ObstacleReader {
 public:
  ObstacleReader(const json& object, std::string path, const std::string& file, json& resolved)
      : object_(object), path_(std::move(path)), file_(file), resolved_(resolved) {
    if (!object_.is_object()) fail(path_, "must be a JSON object with a \"type\" (pillar or wall)");
    resolved_ = json::object();
  }

  [[noreturn]] void fail(const std::string& key_path, const std::string& why) const {
    throw SceneError(file_ + ": " + key_path + ": " + why);
  }
  std::string key_path(const std::string& key) const { return path_ + "." + key; }

  std::string type() {
    const std::string allowed = "pillar, wall";
    const json* v = find("type");
    if (!v) fail(key_path("type"), "missing; required, allowed: " + allowed);
    if (!v->is_string()) fail(key_path("type"), "must be a string; allowed: " + allowed);
    const std::string value = v->get<std::string>();
    if (value != "pillar" && value != "wall") fail(key_path("type"), "'" + value + "' is not allowed; allowed: " + allowed);
    resolved_["type"] = value;
    return value;
  }

  // required: no default; else absent means `fallback`.
  double number(const std::string& key, bool required, double fallback, double lo, double hi,
                const std::string& allowed, const std::string& kind) {
    double value = fallback;
    const json* v = find(key);
    if (!v && required) fail(key_path(key), "missing; required for a " + kind + ", allowed: " + allowed);
    if (v) {
      if (!v->is_number()) fail(key_path(key), "must be a number; allowed: " + allowed);
      value = v->get<double>();
      if (!std::isfinite(value) || value < lo || value > hi)
        fail(key_path(key), text(value) + " is out of range; allowed: " + allowed);
    }
    resolved_[key] = value;
    return value;
  }

  std::array<double, 2> direction(const std::string& key) {
    const std::string allowed = "[nx, ny], finite, not both 0 (it need not be unit length)";
    const json* v = find(key);
    if (!v) fail(key_path(key), "missing; required for a wall, allowed: " + allowed);
    if (!v->is_array() || v->size() != 2 || !(*v)[0].is_number() || !(*v)[1].is_number())
      fail(key_path(key), "must be an array of two numbers; allowed: " + allowed);
    const std::array<double, 2> value{(*v)[0].get<double>(), (*v)[1].get<double>()};
    const double length = std::hypot(value[0], value[1]);
    if (!std::isfinite(value[0]) || !std::isfinite(value[1]) || !std::isfinite(length) || !(length > 0.0))
      fail(key_path(key), "[" + text(value[0]) + ", " + text(value[1]) + "] is not allowed; allowed: " + allowed);
    resolved_[key] = value;
    return value;
  }

  void finish() const {
    std::string known;
    for (const std::string& k : used_) known += (known.empty() ? "" : ", ") + k;
    for (auto it = object_.begin(); it != object_.end(); ++it)
      if (std::find(used_.begin(), used_.end(), it.key()) == used_.end())
        fail(key_path(it.key()), "unknown key; allowed here: " + known);
  }

 private:
  const json* find(const std::string& key) {
    used_.push_back(key);
    const auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }

  const json& object_;
  std::string path_;
  const std::string& file_;
  json& resolved_;
  std::vector<std::string> used_;
};

constexpr double kCoordinateLimitMm = 1e3;  // as worm.position_mm

physics::Obstacle read_obstacle(ObstacleReader& r) {
  const std::string type = r.type();
  const std::string coordinate = "-1000..1000 mm";
  const double x = 1e-3 * r.number("x_mm", true, 0.0, -kCoordinateLimitMm, kCoordinateLimitMm, coordinate, type);
  const double y = 1e-3 * r.number("y_mm", true, 0.0, -kCoordinateLimitMm, kCoordinateLimitMm, coordinate, type);
  physics::Obstacle o;
  if (type == "pillar") {
    const double radius = 1e-3 * r.number("radius_mm", true, 0.0, 1e-3, 100.0, "0.001..100 mm", type);
    const double mu = r.number("mu", false, 0.0, 0.0, 10.0, "0..10", type);
    o = physics::make_pillar(x, y, radius, mu);
  } else {
    const auto normal = r.direction("normal");
    const double mu = r.number("mu", false, 0.0, 0.0, 10.0, "0..10", type);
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
    resolved.push_back(json::object());
    ObstacleReader r((*value)[i], obstacle_path(i), file, resolved.back());
    out.push_back(read_obstacle(r));
  }
  return out;
}

void check_start_clear_of_obstacles(const Scene& scene) {
  const std::vector<physics::Obstacle>& obstacles = scene.physics.obstacles;
  if (obstacles.empty()) return;
  const physics::Model model = physics::Model::worm(scene.physics);
  const physics::State start = model.initial_state(scene.pose);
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
      throw SceneError(scene.source + ": " + obstacle_path(k) + ": the worm starts inside this " +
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
