// The backends by their scene names, and which fixed-point formats each can
// run at: what a scene file or the command line may ask for. Header-only, so
// that the scene parser checks a name and formats without linking the
// engines (or the Verilator model) themselves.
#pragma once

#include <array>
#include <string>

#include "hls/lw_formats.hpp"
#include "hls/lw_host_port.hpp"  // format_name

namespace lockworm::engine {

inline constexpr std::array<const char*, 3> kBackendNames = {"rtl", "hls", "float"};

inline bool is_backend(const std::string& name) {
  for (const char* n : kBackendNames)
    if (name == n) return true;
  return false;
}

// "rtl, hls, float", for messages.
inline std::string backend_list() {
  std::string out;
  for (const char* n : kBackendNames) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

// Why `name` cannot run at `formats`, or "" when it can: the check
// make_backend makes, for callers that report it in their own terms (the
// scene loader names the key).
inline std::string formats_error(const std::string& name, const hls::Formats& formats) {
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

}  // namespace lockworm::engine
