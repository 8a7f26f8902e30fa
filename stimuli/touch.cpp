#include "stimuli/touch.hpp"

#include "analysis/responses.hpp"

namespace lockworm::stimuli {

std::string TouchStimulus::type() const {
  switch (kind) {
    case Kind::gentle: return "touch";
    case Kind::harsh: return "harsh_touch";
    case Kind::tap: return "tap";
  }
  return "?";
}

void TouchStimulus::expose(const Sample& sample, Exposure& e) const {
  if (!active(*this, sample.t)) return;
  const bool anterior = position < 0.5;
  switch (kind) {
    case Kind::gentle: (anterior ? e.gentle_anterior_uN : e.gentle_posterior_uN) += force_uN; break;
    case Kind::harsh: (anterior ? e.harsh_anterior_uN : e.harsh_posterior_uN) += force_uN; break;
    case Kind::tap:
      e.gentle_anterior_uN += force_uN;
      e.gentle_posterior_uN += force_uN;
      break;
  }
}

std::vector<neural::Sense> TouchStimulus::senses() const {
  using neural::Sense;
  const bool anterior = position < 0.5;
  switch (kind) {
    case Kind::gentle: return {anterior ? Sense::gentle_touch_anterior : Sense::gentle_touch_posterior};
    case Kind::harsh: return {anterior ? Sense::harsh_touch_anterior : Sense::harsh_touch_posterior};
    case Kind::tap: return {Sense::gentle_touch_anterior, Sense::gentle_touch_posterior};
  }
  return {};
}

Stimulus::LogColumns TouchStimulus::log_columns() const {
  LogColumns c;
  if (kind != Kind::tap) c.position = position;
  c.force_uN = force_uN;
  return c;
}

nlohmann::json timed_response(const std::string& type, double time, double duration, double force_uN,
                              const analysis::MidlineRecord& frames) {
  const auto latency = analysis::reversal_latency(frames, time);
  return {{"type", type},
          {"time_s", time},
          {"force_uN", force_uN},
          {"reversal_latency_s", latency ? nlohmann::json(*latency) : nlohmann::json(nullptr)},
          // Along the body axis, forward positive, over the stimulus and the
          // same time just before it.
          {"speed_before_mm_per_s", 1e3 * analysis::axial_speed(frames, time - duration, time)},
          {"speed_during_mm_per_s", 1e3 * analysis::axial_speed(frames, time, time + duration)}};
}

nlohmann::json TouchStimulus::response(const analysis::MidlineRecord& frames) const {
  nlohmann::json r = timed_response(type(), time, duration, force_uN, frames);
  if (kind != Kind::tap) r["position"] = position;
  return r;
}

std::shared_ptr<const Stimulus> TouchStimulus::read(scene::Reader& s, Kind kind) {
  auto t = std::make_shared<TouchStimulus>();
  t->kind = kind;
  t->time = s.number("time_s", t->time, 0.0, 1e5, "0..1e5 s");
  t->duration = s.number("duration_s", kind == Kind::tap ? 0.2 : t->duration, 1e-6, 1e5, "1e-6..1e5 s");
  if (kind != Kind::tap) t->position = s.number("position", t->position, 0.0, 1.0, "0..1 (0 = head, 1 = tail)");
  t->force_uN = s.number("force_uN", kind == Kind::harsh ? 100.0 : t->force_uN, 0.0, 1e4, "0..10000 uN");
  return t;
}

}  // namespace lockworm::stimuli
