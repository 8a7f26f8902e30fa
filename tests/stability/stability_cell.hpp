// One cell of the stability matrix: a worm model at some extreme setting,
// stepped under the seed's sine driver, watched after every step by checks
// that are independent of the stepper's own divergence guard:
//  - every position and velocity finite;
//  - no node below the floor by more than a tolerance;
//  - the energy balance of a passive system with dissipation: the total
//    energy (kinetic + springs + active muscles + FEM + gravity) may only
//    grow by the work the activation changes put in, E(t) <= E(0) + W(t),
//    where W(t) sums PE(x, theta_new) - PE(x, theta_old) at the instant the
//    driver changes theta (the muscles' energy at fixed positions).
// A cell ends either after its steps (completed) or with the stepper's
// DivergenceError, whose step, time and node must be consistent with the
// run. Any other exception is a failure of the simulator, not an outcome.
#pragma once

#include <cstdint>
#include <string>

#include "physics/body.hpp"
#include "physics/params.hpp"
#include "physics/sine_driver.hpp"

namespace lockworm::stability {

struct Cell {
  std::string name;
  physics::ModelParams params;
  physics::Pose pose;
  physics::SineDriverParams driver;
  double duration = 0.2;           // s of simulated time, but at most max_steps steps
  std::int64_t max_steps = 2000;
  // 1: the energy balance after every step (two extra energy evaluations
  // per step). n > 1, for long runs: the energy only every n-th step, for
  // its growth between the run's two halves; penetration and finiteness are
  // checked after every step either way.
  int check_every = 1;
};

struct CellResult {
  bool completed = false;
  std::int64_t steps = 0;          // steps taken (the last one that threw not counted)
  double sim_seconds = 0.0;
  // DivergenceError, when the run stopped with it.
  std::string divergence;
  std::int64_t divergence_step = -1;
  double divergence_time = 0.0;
  int divergence_node = -2;
  // What the independent checks saw on every completed step.
  bool all_finite = true;
  double max_penetration = 0.0;    // m below the floor, >= 0
  double max_energy_excess = 0.0;  // max over t of (E(t) - E(0) - W(t)) / energy scale
  double energy_scale = 0.0;       // J: max(E(0), max E(t), max W(t))
  bool energy_balance_checked = false;
  // Largest energy in the second half of the run over that in the first:
  // a periodic drive on a stable body keeps it near 1, a slow blow-up not.
  double energy_growth = 0.0;
  double final_distance = 0.0;     // m, centroid displacement (informative)
};

CellResult run_cell(const Cell& cell);

// One line for the logs and the doc's table: outcome, steps, the checks.
std::string describe(const Cell& cell, const CellResult& r);

}  // namespace lockworm::stability
