#include "scene/media.hpp"

#include <algorithm>
#include <string>

namespace lockworm::scene {

namespace {

// The plate, Coulomb friction, optional resistive-force drag.
void read_agar(Reader& m, physics::ModelParams& p) {
  p.floor = m.boolean("floor", p.floor);
  p.mu_along = m.number("mu_along", p.mu_along, 0.0, 10.0, "0..10");
  p.mu_across = m.number("mu_across", p.mu_across, 0.0, 10.0, "0..10");
  if (!m.boolean("gravity", true)) p.gravity = physics::Vec3::Zero();
  p.drag_normal = m.number("drag_normal_pa_s", 0.0, 0.0, 1e3, "0..1000 Pa s per unit body length");
  p.drag_tangential = p.drag_normal / m.number("drag_ratio", 10.0, 1.0, 1e3, "1..1000 (normal over tangential)");
}

// Resistive-force drag from the viscosity (Gray & Hancock 1955), no plate
// and no net weight (a worm is nearly neutrally buoyant) unless the scene
// asks for them.
void read_liquid(Reader& m, physics::ModelParams& p) {
  p.floor = m.boolean("floor", false);
  p.mu_along = m.number("mu_along", p.mu_along, 0.0, 10.0, "0..10");
  p.mu_across = m.number("mu_across", p.mu_across, 0.0, 10.0, "0..10");
  if (!m.boolean("gravity", false)) p.gravity = physics::Vec3::Zero();
  const double viscosity = m.number("viscosity_pa_s", 1e-3, 1e-5, 100.0, "1e-5..100 Pa s (water: 1e-3)");
  const auto drag = physics::slender_body_drag(viscosity, p.body.length, p.body.radius);
  p.drag_tangential = drag.tangential;
  p.drag_normal = drag.normal;
}

}  // namespace

const std::vector<MediumKind>& medium_kinds() {
  static const std::vector<MediumKind> kinds = {{"agar", read_agar}, {"liquid", read_liquid}};
  return kinds;
}

void read_medium(Reader& m, physics::ModelParams& p) {
  std::vector<std::string> types;
  for (const MediumKind& k : medium_kinds()) types.emplace_back(k.type);
  const std::string type = m.choice("type", "agar", types);
  std::find_if(medium_kinds().begin(), medium_kinds().end(), [&](const MediumKind& k) { return type == k.type; })
      ->read(m, p);
}

}  // namespace lockworm::scene
