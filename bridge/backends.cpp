#include "bridge/backends.hpp"

#include <stdexcept>

namespace lockworm::neural {

std::unique_ptr<NeuralBackend> make_backend(const std::string& name, const Network& network, double dt_s,
                                            const RtlOptions& rtl) {
  if (name == "float") return make_float_backend(network, dt_s);
  if (name == "hls") return std::make_unique<FixedPointBackend>("hls", std::make_unique<hls::HlsHostPort>(), network, dt_s);
  if (name == "rtl") return std::make_unique<FixedPointBackend>("rtl", std::make_unique<RtlHostPort>(rtl), network, dt_s);
  throw std::invalid_argument("neural backend '" + name + "'; allowed: rtl, hls, float");
}

RtlHostPort* rtl_port(NeuralBackend& backend) {
  auto* fixed = dynamic_cast<FixedPointBackend*>(&backend);
  return fixed ? dynamic_cast<RtlHostPort*>(&fixed->port()) : nullptr;
}

}  // namespace lockworm::neural
