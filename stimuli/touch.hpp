// Timed mechanical stimuli: gentle touch (an eyelash), harsh touch (a wire
// pick) and a tap on the plate, each a registered kind of stimuli/stimulus.hpp.
#pragma once

#include "stimuli/stimulus.hpp"

namespace lockworm::stimuli {

// force_uN on the body at `position` (0 = head, 1 = tail) from time for
// duration. Gentle touch: the anterior half is sensed by ALM/AVM, the
// posterior by PLM/PVM (Chalfie et al. 1985); harsh touch: by FLP and PVD
// (Way & Chalfie 1989); a tap on the plate shakes the whole body: every
// gentle touch neuron feels force_uN (Rankin et al. 1990).
class TouchStimulus final : public Stimulus {
 public:
  enum class Kind { gentle, harsh, tap };
  Kind kind = Kind::gentle;
  double time = 0.0;      // s
  double duration = 1.0;  // s
  double position = 0.1;  // body fraction (not used by a tap)
  double force_uN = 1.0;

  TouchStimulus() = default;
  TouchStimulus(Kind k, double time_s, double duration_s, double position_fraction, double force)
      : kind(k), time(time_s), duration(duration_s), position(position_fraction), force_uN(force) {}

  std::string type() const override;
  void expose(const Sample& sample, Exposure& exposure) const override;
  std::vector<neural::Sense> senses() const override;
  std::optional<std::pair<double, double>> window() const override { return std::pair{time, time + duration}; }
  LogColumns log_columns() const override;
  nlohmann::json response(const analysis::MidlineRecord& frames) const override;

  static std::shared_ptr<const Stimulus> read(scene::Reader& r, Kind kind);
};

// The summary entry of a timed mechanical stimulus: its reversal latency and
// the speed along the body before and during it (analysis/responses.hpp).
nlohmann::json timed_response(const std::string& type, double time, double duration, double force_uN,
                              const analysis::MidlineRecord& frames);

}  // namespace lockworm::stimuli
