// A vibrating plate: from `time` for `duration` the plate shakes at
// `frequency_hz`, and every gentle touch neuron (ALM, AVM, PLM, PVM) feels
// the force of a raised cosine, F(t) = amplitude (1 - cos 2 pi f (t - time)) / 2,
// as it feels a tap (Rankin et al. 1990 deliver taps as plate vibrations). A
// sample feels the force's mean over its neural step, computed in closed
// form, so a vibration faster than the neural step is not aliased: it is
// felt as its mean, amplitude / 2.
#pragma once

#include "stimuli/stimulus.hpp"

namespace lockworm::stimuli {

class PlateVibration final : public Stimulus {
 public:
  double time = 0.0;          // s
  double duration = 1.0;      // s
  double frequency_hz = 10.0;
  double amplitude_uN = 1.0;  // the peak force

  // The mean force over [t0, t1), within the vibration's window.
  double mean_force_uN(double t0, double t1) const;

  std::string type() const override { return "vibration"; }
  void expose(const Sample& sample, Exposure& exposure) const override;
  std::vector<neural::Sense> senses() const override {
    return {neural::Sense::gentle_touch_anterior, neural::Sense::gentle_touch_posterior};
  }
  std::optional<std::pair<double, double>> window() const override { return std::pair{time, time + duration}; }
  LogColumns log_columns() const override;
  nlohmann::json response(const analysis::MidlineRecord& frames) const override;

  static std::shared_ptr<const Stimulus> read(scene::Reader& r);
};

}  // namespace lockworm::stimuli
