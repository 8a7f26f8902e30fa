#include "stimuli/vibration.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "stimuli/touch.hpp"

namespace lockworm::stimuli {

double PlateVibration::mean_force_uN(double t0, double t1) const {
  const double a = std::max(t0, time), b = std::min(t1, time + duration);
  if (!(b > a) || !(t1 > t0)) return 0.0;
  // The integral of (1 - cos w (t - time)) / 2 over [a, b], averaged over [t0, t1).
  const double w = 2.0 * std::numbers::pi * frequency_hz;
  const double integral = 0.5 * ((b - a) - (std::sin(w * (b - time)) - std::sin(w * (a - time))) / w);
  return amplitude_uN * integral / (t1 - t0);
}

void PlateVibration::expose(const Sample& sample, Exposure& e) const {
  // A sample without a step (dt 0) feels the instantaneous force.
  const double f = sample.dt > 0.0 ? mean_force_uN(sample.t, sample.t + sample.dt)
                   : active(*this, sample.t)
                       ? amplitude_uN * 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * frequency_hz * (sample.t - time)))
                       : 0.0;
  e.gentle_anterior_uN += f;
  e.gentle_posterior_uN += f;
}

Stimulus::LogColumns PlateVibration::log_columns() const { return {{}, amplitude_uN, {}, {}}; }

nlohmann::json PlateVibration::response(const analysis::MidlineRecord& frames) const {
  nlohmann::json r = timed_response(type(), time, duration, amplitude_uN, frames);
  r["frequency_hz"] = frequency_hz;
  return r;
}

std::shared_ptr<const Stimulus> PlateVibration::read(scene::Reader& s) {
  auto v = std::make_shared<PlateVibration>();
  v->time = s.number("time_s", v->time, 0.0, 1e5, "0..1e5 s");
  v->duration = s.number("duration_s", v->duration, 1e-6, 1e5, "1e-6..1e5 s");
  v->frequency_hz = s.number("frequency_hz", v->frequency_hz, 0.1, 1e4, "0.1..10000 Hz");
  v->amplitude_uN = s.number("amplitude_uN", v->amplitude_uN, 0.0, 1e4, "0..10000 uN (the peak force)");
  return v;
}

}  // namespace lockworm::stimuli
