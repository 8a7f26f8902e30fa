// The run report: one self-contained HTML page (DIR/report.html) that shows a
// run in any browser, from disk, with no server and no network. It is built
// from the run folder's output files only (docs/scene.md, "Outputs"), so
// `lockworm report DIR` can rebuild it later; the page's JavaScript (web/) is
// bundled at build time and compiled into the program. What the page shows
// and how the data is encoded: docs/report.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace lockworm::report {

// A missing or malformed input file. The message names the file (and the line
// where there is one) and what is allowed.
class ReportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads RUN_DIR's summary.json, scene.resolved.json and trajectory.csv (and
// neurons.csv, muscles.csv, stimuli.csv when present) and writes the page to
// html_path: first to html_path + ".partial", renamed when complete, so a
// failure never leaves a half-written page. The same run folder gives the
// same bytes.
void write_report(const std::filesystem::path& run_dir, const std::filesystem::path& html_path);

// The page write_report writes, to `out` as it is built (its large arrays are
// read from the run's files as they are written, never held whole), or as text.
void render_report(const std::filesystem::path& run_dir, std::ostream& out);
std::string render_report(const std::filesystem::path& run_dir);

// ---- The pieces below are part of the contract with web/ and the tests. ----

// Playback keeps about this many frames per simulated second, but never
// fewer than kMinPlaybackFrames (short runs keep every recorded frame up to
// that) and never more than kMaxPlaybackFrames (long runs are sampled more
// sparsely so the page stays a few MB).
inline constexpr double kPlaybackFramesPerSecond = 30.0;
inline constexpr std::size_t kMinPlaybackFrames = 240;
inline constexpr std::size_t kMaxPlaybackFrames = 3600;

// Indices of the recorded trajectory rows the page keeps: every stride-th row
// from the first, plus the last (which may fall between strides).
std::vector<std::size_t> playback_rows(std::size_t recorded_rows, double sim_seconds);

// Standard base64 (RFC 4648, with padding).
std::string base64_encode(std::span<const std::uint8_t> bytes);

// Values quantised to the full uint16 range between lo and hi:
// q = round((v - lo) / (hi - lo) * 65535), decoded as lo + q * (hi - lo) / 65535
// (all lo when hi == lo). The bytes are little-endian.
void append_quantised(std::vector<std::uint8_t>& out, double value, double lo, double hi);

}  // namespace lockworm::report
