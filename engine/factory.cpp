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
  throw std::invalid_argument("neural backend '" + name + "'; allowed: " + backend_list());
}

std::unique_ptr<NeuralBackend> make_backend(const std::string& name, const Network& network, double dt_s,
                                            const hls::Formats& formats, const RtlOptions& rtl) {
  if (!is_backend(name))
    throw std::invalid_argument("neural backend '" + name + "'; allowed: " + backend_list());
  if (const std::string why = formats_error(name, formats); !why.empty())
    throw std::invalid_argument("neural backend '" + name + "' at " + hls::format_name(formats) + ": " + why);
  if (name == "hls")
    return std::make_unique<FixedPointBackend>("hls", std::make_unique<hls::HlsHostPort>(formats), network, dt_s,
                                               formats);
  return std::make_unique<FixedPointBackend>("rtl", std::make_unique<RtlHostPort>(rtl, formats), network, dt_s,
                                             formats);
}

RtlHostPort* rtl_port(NeuralBackend& backend) {
  return dynamic_cast<RtlHostPort*>(backend.host_port());
}

}  // namespace lockworm::engine
