#include "tests/stability/stability_cell.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "physics/forces.hpp"
#include "physics/integrator.hpp"
#include "physics/model.hpp"

namespace lockworm::stability {

namespace {

Eigen::Vector2d centroid(const physics::VecX& x) {
  Eigen::Vector2d c(0.0, 0.0);
  const Eigen::Index n = x.size() / 3;
  for (Eigen::Index i = 0; i < n; ++i) c += Eigen::Vector2d(x[3 * i], x[3 * i + 1]);
  return c / static_cast<double>(n);
}

}  // namespace

CellResult run_cell(const Cell& cell) {
  const physics::Model model = physics::Model::worm(cell.params);
  physics::State s = model.initial_state(cell.pose);
  physics::Stepper stepper(model);
  const physics::ModelParams& p = model.params();
  const auto steps = std::min<std::int64_t>(cell.max_steps, std::max<std::int64_t>(1, std::llround(cell.duration / p.dt)));

  CellResult r;
  s.theta = physics::sine_theta(cell.driver, 0.0);
  const Eigen::Vector2d start = centroid(s.x);
  const double e0 = physics::kinetic_energy(model, s.v) + physics::potential_energy(model, s.x, s.theta);
  double injected = 0.0;  // W(t)
  double e_max = e0;
  double w_max = 0.0;
  double worst_excess = 0.0;  // in J, scaled at the end
  const bool balance = cell.check_every == 1;
  double first_half_max = 0.0, second_half_max = 0.0;
  for (std::int64_t k = 0; k < steps; ++k) {
    const bool check = (k + 1) % cell.check_every == 0 || k + 1 == steps;
    const physics::VecX theta = physics::sine_theta(cell.driver, s.time);
    // The energy the new activation adds at fixed positions.
    if (balance)
      injected += physics::potential_energy(model, s.x, theta) - physics::potential_energy(model, s.x, s.theta);
    s.theta = theta;
    try {
      stepper.step(s);
    } catch (const physics::DivergenceError& e) {
      r.divergence = e.what();
      r.divergence_step = e.step;
      r.divergence_time = e.time;
      r.divergence_node = e.node;
      break;
    }
    r.steps = k + 1;
    if (!s.x.allFinite() || !s.v.allFinite()) {
      r.all_finite = false;
      break;
    }
    // Without a floor (a liquid) nothing can be penetrated.
    for (int i = 0; p.floor && i < model.node_count(); ++i)
      r.max_penetration = std::max(r.max_penetration, p.floor_height - s.x[3 * i + 2]);
    if (!check) continue;
    const double e = physics::kinetic_energy(model, s.v) + physics::potential_energy(model, s.x, s.theta);
    e_max = std::max(e_max, e);
    double& half_max = 2 * (k + 1) <= steps ? first_half_max : second_half_max;
    half_max = std::max(half_max, e);
    if (balance) {
      w_max = std::max(w_max, std::abs(injected));
      worst_excess = std::max(worst_excess, e - e0 - injected);
    }
  }
  r.energy_balance_checked = balance;
  r.energy_growth = first_half_max > 0.0 ? second_half_max / first_half_max : 0.0;
  r.completed = r.divergence.empty() && r.all_finite && r.steps == steps;
  r.sim_seconds = s.time;
  r.energy_scale = std::max({std::abs(e0), e_max, w_max, 1e-300});
  r.max_energy_excess = worst_excess / r.energy_scale;
  r.final_distance = (centroid(s.x) - start).norm();
  return r;
}

std::string describe(const Cell& cell, const CellResult& r) {
  std::ostringstream o;
  o << cell.name << " [" << physics::to_string(cell.params.integrator) << ", dt " << cell.params.dt << " s]: ";
  if (r.completed)
    o << "completed " << r.steps << " steps (" << r.sim_seconds << " s)";
  else if (!r.divergence.empty())
    o << "diverged cleanly after " << r.steps << " steps: " << r.divergence;
  else
    o << "STOPPED WITHOUT AN ERROR after " << r.steps << " steps (finite " << r.all_finite << ")";
  o << "; max penetration " << r.max_penetration * 1e6 << " um, ";
  if (r.energy_balance_checked) o << "energy excess " << r.max_energy_excess << " of " << r.energy_scale << " J, ";
  o << "energy growth " << r.energy_growth << ", moved " << r.final_distance * 1e3 << " mm";
  return o.str();
}

}  // namespace lockworm::stability
