#include "engine/factory.hpp"

#include <stdexcept>

namespace lockworm::engine {

// The backends run the networks of neural/: its vocabulary is theirs.
using namespace neural;

std::unique_ptr<NeuralBackend> make_backend(const std::string& name, const Network& network, double dt_s,
                                            const RtlOptions& rtl) {
  if (name == "float") return make_float_backend(network, dt_s);
  if (name == "hls") return std::make_unique<FixedPointBackend>("hls", std::make_unique<hls::HlsHostPort>(), network, dt_s);
  if (name == "rtl") return std::make_unique<FixedPointBackend>("rtl", std::make_unique<RtlHostPort>(rtl), network, dt_s);
  throw std::invalid_argument("neural backend '" + name + "'; allowed: rtl, hls, float");
}

std::string formats_error(const std::string& name, const hls::Formats& formats) {
  if (name == "float") return "the float backend computes in double precision and has no fixed-point formats";
  if (name == "rtl" && !(formats == hls::kDefaultFormats))
    return "the rtl backend is built at " + hls::format_name(hls::kDefaultFormats) +
           "; other widths run on the hls backend";
  if ((name == "hls" || name == "rtl") && !hls::formats_allowed(formats))
    return "formats v_frac " + std::to_string(formats.v_frac) + ", k_frac " + std::to_string(formats.k_frac) +
           " are outside the allowed range: v_frac " + std::to_string(hls::kVFracMin) + ".." +
           std::to_string(hls::kVFracMax) + ", k_frac " + std::to_string(hls::kKFracMin) + ".." +
           std::to_string(hls::kKFracMax);
  return "";
}

std::unique_ptr<NeuralBackend> make_backend(const std::string& name, const Network& network, double dt_s,
                                            const hls::Formats& formats, const RtlOptions& rtl) {
  if (name != "rtl" && name != "hls" && name != "float")
    throw std::invalid_argument("neural backend '" + name + "'; allowed: rtl, hls, float");
  if (const std::string why = formats_error(name, formats); !why.empty())
    throw std::invalid_argument("neural backend '" + name + "' at " + hls::format_name(formats) + ": " + why);
  if (name == "hls")
    return std::make_unique<FixedPointBackend>("hls", std::make_unique<hls::HlsHostPort>(formats), network, dt_s,
                                               formats);
  return std::make_unique<FixedPointBackend>("rtl", std::make_unique<RtlHostPort>(rtl, formats), network, dt_s,
                                             formats);
}

RtlHostPort* rtl_port(NeuralBackend& backend) {
  auto* fixed = dynamic_cast<FixedPointBackend*>(&backend);
  return fixed ? dynamic_cast<RtlHostPort*>(&fixed->port()) : nullptr;
}

}  // namespace lockworm::engine
