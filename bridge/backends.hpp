// The one place that builds a neural backend by its scene name: the
// program, the tests and the benchmarks all go through here.
#pragma once

#include <memory>
#include <string>

#include "bridge/neural_backend.hpp"
#include "bridge/rtl_host_port.hpp"

namespace lockworm::neural {

// name: "rtl", "hls" or "float" (std::invalid_argument otherwise). The RTL
// options apply to "rtl" only.
std::unique_ptr<NeuralBackend> make_backend(const std::string& name, const Network& network, double dt_s,
                                            const RtlOptions& rtl = {});

// The Verilator model behind an rtl backend (tracing, fault injection), or
// nullptr for the other backends.
RtlHostPort* rtl_port(NeuralBackend& backend);

}  // namespace lockworm::neural
