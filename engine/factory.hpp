// The one place that builds a neural backend by its scene name: the
// program, the tests and the benchmarks all go through here.
#pragma once

#include <memory>
#include <string>

#include "engine/backend.hpp"
#include "engine/backend_names.hpp"
#include "engine/rtl_host_port.hpp"

namespace lockworm::engine {

// name: "rtl", "hls" or "float" (std::invalid_argument otherwise), the
// fixed-point backends at the default formats (V Q7.8 / K Q1.14). The RTL
// options apply to "rtl" only.
std::unique_ptr<NeuralBackend> make_backend(const std::string& name, const neural::Network& network, double dt_s,
                                            const RtlOptions& rtl = {});

// The same at explicit engine formats (the scene's driver.engine_formats):
// "hls" runs at any allowed formats (hls::formats_allowed); "rtl" only at the
// formats its Verilator model is built with, the defaults; "float" has no
// formats. Anything else is std::invalid_argument with the reason. E.g. the
// hls backend at V Q7.6 / K Q1.10:
//   make_backend("hls", network, dt_s, hls::Formats{.v_frac = 6, .k_frac = 10})
std::unique_ptr<NeuralBackend> make_backend(const std::string& name, const neural::Network& network, double dt_s,
                                            const hls::Formats& formats, const RtlOptions& rtl = {});


// The Verilator model behind an rtl backend (tracing, fault injection), or
// nullptr for the other backends.
RtlHostPort* rtl_port(NeuralBackend& backend);

}  // namespace lockworm::engine
