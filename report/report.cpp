#include "report/report.hpp"

#include "anatomy/neurons.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <ostream>
#include <span>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>
#include <system_error>
#include <utility>

#include <nlohmann/json.hpp>

#include "analysis/gait.hpp"
#include "neural/csv.hpp"
#include "scene/scene.hpp"
#include "physics/body.hpp"
#include "physics/model.hpp"
#include "physics/sine_driver.hpp"
#include "report/bundle.hpp"
#include "run/atomic_file.hpp"
#include "run/hdf5.hpp"

namespace lockworm::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::string_view kRunFolder =
    "a lockworm run folder holds summary.json, scene.resolved.json and trajectory.csv, or run.h5 with "
    "run.format \"hdf5\" (lockworm run SCENE --out DIR writes them)";
// With run.format "hdf5" the run's tables are datasets of this file.
constexpr const char* kHdf5File = "run.h5";

std::string read_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ReportError(file.string() + ": cannot be read (missing?); " + std::string(kRunFolder));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

int line_at(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
}

// "FILE:LINE: " at the first line naming the key (JSON files carry no line
// numbers once parsed), or "FILE: " when the key is absent altogether.
std::string key_location(const fs::path& file, std::string_view text, std::string_view key) {
  const std::string quoted = "\"" + std::string(key) + "\"";
  const std::size_t at = text.find(quoted);
  if (at == std::string_view::npos) return file.string() + ": ";
  return file.string() + ":" + std::to_string(line_at(text, at)) + ": ";
}

json parse_json_file(const fs::path& file, std::string& text) {
  text = read_file(file);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    const std::size_t at = e.byte > 0 ? e.byte - 1 : 0;
    std::string what = e.what();
    if (const std::size_t end = what.find("] "); what.starts_with("[json.exception") && end != std::string::npos)
      what.erase(0, end + 2);
    throw ReportError(file.string() + ":" + std::to_string(line_at(text, at)) + ": not valid JSON (" + what +
                      "); allowed: the JSON file lockworm run writes");
  }
}

// What the report needs from summary.json.
struct SummaryFile {
  json document;
  double sim_seconds = 0.0;
  std::int64_t steps = 0;
  std::int64_t trajectory_every = 1;
};

SummaryFile read_summary(const fs::path& file) {
  std::string text;
  SummaryFile s;
  s.document = parse_json_file(file, text);
  if (!s.document.is_object())
    throw ReportError(file.string() + ":1: not a JSON object; allowed: the object lockworm run writes");
  auto number = [&](const json& where, const std::string& key, const std::string& key_path, double lo) {
    const auto it = where.find(key);
    if (it == where.end() || !it->is_number() || !std::isfinite(it->get<double>()) || it->get<double>() < lo)
      throw ReportError(key_location(file, text, key) + key_path + ": " +
                        (it == where.end() ? std::string("missing") : "'" + it->dump() + "' is not allowed") +
                        "; allowed: a number >= " + std::to_string(static_cast<long long>(lo)));
    return it->get<double>();
  };
  auto integer = [&](const json& where, const std::string& key, const std::string& key_path, std::int64_t lo) {
    const auto it = where.find(key);
    if (it == where.end() || !it->is_number_integer() || it->get<std::int64_t>() < lo)
      throw ReportError(key_location(file, text, key) + key_path + ": " +
                        (it == where.end() ? std::string("missing") : "'" + it->dump() + "' is not allowed") +
                        "; allowed: an integer >= " + std::to_string(lo));
    return it->get<std::int64_t>();
  };
  s.sim_seconds = number(s.document, "sim_seconds", "sim_seconds", 0);
  s.steps = integer(s.document, "steps", "steps", 0);
  const auto trajectory = s.document.find("trajectory");
  if (trajectory == s.document.end() || !trajectory->is_object())
    throw ReportError(key_location(file, text, "trajectory") +
                      "trajectory: missing or not an object; allowed: {\"every_steps\": n, ...}");
  s.trajectory_every = integer(*trajectory, "every_steps", "trajectory.every_steps", 1);
  return s;
}

// A table of numbers of the run (trajectory, neurons, muscles): column
// names, then records of finite numbers, one per column, read one record at
// a time: a long run's tables are far larger than what the page keeps of
// them. From NAME.csv or the dataset /NAME of run.h5.
class NumericTable {
 public:
  virtual ~NumericTable() = default;
  virtual const std::vector<std::string>& header() const = 0;
  // Where the record read last is ("FILE:LINE: "), the header, and the
  // first record.
  virtual std::string where() const = 0;
  virtual std::string where_header() const = 0;
  virtual std::string where_first() const = 0;
  // The next record, one value per header column; false at the end.
  virtual bool next(std::vector<double>& values) = 0;
};

// The CSV file: a header line of column names, then one record per line,
// every field a finite decimal number.
class NumericCsv final : public NumericTable {
 public:
  explicit NumericCsv(fs::path file) : file_(std::move(file)), in_(file_, std::ios::binary) {
    if (!in_) throw ReportError(file_.string() + ": cannot be read (missing?); " + std::string(kRunFolder));
    if (!read_line()) throw ReportError(file_.string() + ":1: empty; allowed: a header line, then one record per line");
    std::size_t from = 0;
    while (true) {
      const std::size_t comma = line_.find(',', from);
      header_.push_back(line_.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
      if (comma == std::string::npos) break;
      from = comma + 1;
    }
  }

  const std::vector<std::string>& header() const override { return header_; }
  std::string where() const override { return file_.string() + ":" + std::to_string(line_number_) + ": "; }
  std::string where_header() const override { return file_.string() + ":1: "; }
  std::string where_first() const override { return file_.string() + ":2: "; }

  bool next(std::vector<double>& values) override {
    if (!read_line()) return false;
    values.resize(header_.size());
    const char* p = line_.data();
    const char* const end = p + line_.size();
    std::size_t column = 0;
    while (true) {
      const char* comma = std::find(p, end, ',');
      if (column >= header_.size())
        throw ReportError(where() +
                          field_count_error(column + 1 + static_cast<std::size_t>(std::count(comma, end, ','))));
      double v = 0.0;
      const auto [stop, ec] = std::from_chars(p, comma, v);
      if (p == comma || ec != std::errc() || stop != comma || !std::isfinite(v))
        throw ReportError(where() + "field " + std::to_string(column + 1) + " (" + header_[column] + ") '" +
                          std::string(p, comma) + "' is not allowed; allowed: a finite decimal number");
      values[column++] = v;
      if (comma == end) break;
      p = comma + 1;
    }
    if (column != header_.size()) throw ReportError(where() + field_count_error(column));
    return true;
  }

 private:
  bool read_line() {
    if (!std::getline(in_, line_)) return false;
    ++line_number_;
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    return true;
  }
  std::string field_count_error(std::size_t fields) const {
    return std::to_string(fields) + " fields; allowed: " + std::to_string(header_.size()) +
           ", one per column of the header on line 1";
  }

  fs::path file_;
  std::ifstream in_;
  std::string line_;
  int line_number_ = 0;
  std::vector<std::string> header_;
};

// The dataset of run.h5 (run/hdf5.hpp): its "columns" attribute is the
// header; a record is a row (counted from 1 in messages).
class NumericHdf5 final : public NumericTable {
 public:
  NumericHdf5(const fs::path& file, const std::string& name) try
      : file_(run::Hdf5File::open(file)), table_(file_, name) {
    for (const run::Column& c : table_.columns()) header_.push_back(c.name);
  } catch (const run::OutputError& e) {
    throw ReportError(e.what());
  }

  const std::vector<std::string>& header() const override { return header_; }
  std::string where() const override { return table_.where() + ": row " + std::to_string(row_) + ": "; }
  std::string where_header() const override { return table_.where() + ": attribute columns: "; }
  std::string where_first() const override { return table_.where() + ": row 1: "; }

  bool next(std::vector<double>& values) override {
    try {
      if (!table_.next(values)) return false;
    } catch (const run::OutputError& e) {
      throw ReportError(e.what());
    }
    ++row_;
    for (std::size_t c = 0; c < values.size(); ++c)
      if (!std::isfinite(values[c]))
        throw ReportError(where() + "column " + std::to_string(c + 1) + " (" + header_[c] +
                          ") is not finite; allowed: a finite number");
    return true;
  }

 private:
  run::Hdf5File file_;
  run::Hdf5TableReader table_;
  std::vector<std::string> header_;
  std::uint64_t row_ = 0;
};

// Where a table of the run folder is: RUN_DIR/NAME.csv, or the dataset
// /NAME of RUN_DIR/run.h5 when the run wrote that file.
struct TableSource {
  fs::path run_dir;
  std::string name;

  bool hdf5() const { return fs::exists(run_dir / kHdf5File); }
  // How the page names it (its "source").
  std::string label() const { return hdf5() ? std::string(kHdf5File) + ":/" + name : name + ".csv"; }
  bool exists() const {
    if (!hdf5()) return fs::exists(run_dir / (name + ".csv"));
    try {
      return run::Hdf5File::open(run_dir / kHdf5File).has_dataset(name);
    } catch (const run::OutputError& e) {
      throw ReportError(e.what());
    }
  }
  std::unique_ptr<NumericTable> open() const {
    if (hdf5()) return std::make_unique<NumericHdf5>(run_dir / kHdf5File, name);
    return std::make_unique<NumericCsv>(run_dir / (name + ".csv"));
  }
};

std::string number_text(double v) {
  std::ostringstream s;
  s << std::setprecision(9) << v;
  return s.str();
}

// Checks that times never go back.
void check_time_order(const NumericTable& csv, double previous, double time) {
  if (time < previous)
    throw ReportError(csv.where() + "time_s " + number_text(time) + " is before the previous record's " +
                      number_text(previous) + "; allowed: non-decreasing times");
}

// The page's large arrays (positions, kymograph, muscles, neurons) are never
// held whole: each is written as base64 straight into the page, read from
// its file a second time, so a long run's report needs no more memory than a
// short one's (the page itself is capped at kMaxPlaybackFrames frames).

std::uint16_t quantise(double value, double lo, double hi) {
  double q = 0.0;
  if (hi > lo) q = std::round(std::clamp((value - lo) / (hi - lo), 0.0, 1.0) * 65535.0);
  return static_cast<std::uint16_t>(q);
}

// Bytes to base64 (RFC 4648, with padding) as they come.
class Base64Writer {
 public:
  explicit Base64Writer(std::ostream& out) : out_(out) {}
  Base64Writer(const Base64Writer&) = delete;
  Base64Writer& operator=(const Base64Writer&) = delete;

  void byte(std::uint8_t b) {
    group_ = (group_ << 8) | b;
    if (++in_group_ == 3) put_group(4);
  }
  // A quantised value, little-endian (append_quantised's bytes).
  void quantised(double value, double lo, double hi) {
    const std::uint16_t q = quantise(value, lo, hi);
    byte(static_cast<std::uint8_t>(q & 0xff));
    byte(static_cast<std::uint8_t>(q >> 8));
  }
  // Pads the last group and writes what is buffered.
  void finish() {
    if (in_group_ > 0) {
      const int chars = in_group_ + 1;
      group_ <<= 8 * (3 - in_group_);
      put_group(chars);
      buffer_.append(static_cast<std::size_t>(4 - chars), '=');
    }
    out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    buffer_.clear();
  }

 private:
  void put_group(int chars) {
    static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int c = 0; c < chars; ++c) buffer_ += kAlphabet[(group_ >> (18 - 6 * c)) & 63];
    group_ = 0;
    in_group_ = 0;
    if (buffer_.size() >= 1 << 16) {
      out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
      buffer_.clear();
    }
  }

  std::ostream& out_;
  std::string buffer_;
  std::uint32_t group_ = 0;
  int in_group_ = 0;
};

// The page's data with its large arrays left as placeholders: each becomes a
// base64 string written by its own function when the page is written.
class PageData {
 public:
  using Stream = std::function<void(Base64Writer&)>;

  // A placeholder for the string `write` produces.
  json stream(Stream write) {
    streams_.push_back(std::move(write));
    return token(streams_.size() - 1);
  }

  // The data as the page's JSON, the placeholders filled in (in the order
  // the text has them, which is the JSON's key order, not the order they
  // were made in).
  void write(std::ostream& out, const std::string& text) const {
    std::vector<std::pair<std::size_t, std::size_t>> places;  // (offset in text, stream)
    for (std::size_t i = 0; i < streams_.size(); ++i) {
      const std::size_t at = text.find("\"" + token(i) + "\"");
      if (at == std::string::npos) throw std::logic_error("report: placeholder " + token(i) + " missing");
      places.emplace_back(at, i);
    }
    std::sort(places.begin(), places.end());
    std::size_t from = 0;
    for (const auto& [at, i] : places) {
      out.write(text.data() + from, static_cast<std::streamsize>(at - from));
      out << '"';
      Base64Writer w(out);
      streams_[i](w);
      w.finish();
      out << '"';
      from = at + token(i).size() + 2;
    }
    out.write(text.data() + from, static_cast<std::streamsize>(text.size() - from));
  }

 private:
  static std::string token(std::size_t i) { return "@lockworm-stream-" + std::to_string(i) + "@"; }
  std::vector<Stream> streams_;
};

// The frames the page plays: their times, which recorded rows they are, and
// the ranges their node positions and curvature span.
struct Frames {
  std::vector<double> times;
  std::size_t recorded_rows = 0;
  std::size_t stride = 1;
};

// Rows lockworm run records: the initial state, every trajectory_every-th
// step, and the last step when it falls between.
std::size_t expected_trajectory_rows(const SummaryFile& s) {
  const auto every = s.trajectory_every;
  return static_cast<std::size_t>(1 + s.steps / every + (s.steps % every != 0 ? 1 : 0));
}

// Reads and checks the trajectory, calling `kept` with the node positions
// (x y z of every node) of each row the page plays, in order.
using KeptRow = std::function<void(std::span<const double> positions)>;
Frames read_trajectory(const TableSource& source, int nodes, const SummaryFile& summary, const KeptRow& kept) {
  const std::unique_ptr<NumericTable> table = source.open();
  NumericTable& csv = *table;
  const auto& header = csv.header();
  const std::size_t columns = 1 + 3 * static_cast<std::size_t>(nodes);
  const std::string layout = "time_s, then n<i>_x_m, n<i>_y_m, n<i>_z_m of each of the " + std::to_string(nodes) +
                             " nodes of the worm in scene.resolved.json (" + std::to_string(columns) + " columns)";
  if (header.size() != columns)
    throw ReportError(csv.where_header() + std::to_string(header.size()) + " columns; allowed: " + layout);
  for (std::size_t c = 0; c < columns; ++c) {
    const std::string want = c == 0 ? std::string("time_s")
                                    : "n" + std::to_string((c - 1) / 3) + "_" + "xyz"[(c - 1) % 3] + "_m";
    if (header[c] != want)
      throw ReportError(csv.where_header() + "column " + std::to_string(c + 1) + " is '" + header[c] +
                        "'; allowed: '" + want + "' (" + layout + ")");
  }
  Frames frames;
  frames.recorded_rows = expected_trajectory_rows(summary);
  const std::vector<std::size_t> keep = playback_rows(frames.recorded_rows, summary.sim_seconds);
  frames.stride = keep.size() > 1 ? keep[1] - keep[0] : 1;
  frames.times.reserve(keep.size());
  std::vector<double> row;
  std::size_t index = 0;
  std::size_t next_kept = 0;
  double previous = -std::numeric_limits<double>::infinity();
  const std::string rows_allowed = "allowed: " + std::to_string(frames.recorded_rows) +
                                   " records (the initial state, then every trajectory.every_steps of summary.json's "
                                   "steps, and the last step)";
  while (csv.next(row)) {
    if (index >= frames.recorded_rows)
      throw ReportError(csv.where() + "record " + std::to_string(index + 1) + " is one too many; " + rows_allowed);
    check_time_order(csv, previous, row[0]);
    previous = row[0];
    if (next_kept < keep.size() && keep[next_kept] == index) {
      frames.times.push_back(row[0]);
      kept(std::span<const double>(row).subspan(1));
      ++next_kept;
    }
    ++index;
  }
  if (index != frames.recorded_rows)
    throw ReportError(csv.where() + "the file ends after " + std::to_string(index) + " records; " + rows_allowed);
  return frames;
}

// A table of time_s then one value per channel (neurons.csv, muscles.csv):
// its channel names from the header, checked.
std::vector<std::string> channel_names(const NumericTable& csv, std::string_view unit_suffix, std::string_view what) {
  const auto& header = csv.header();
  if (header.empty() || header[0] != "time_s")
    throw ReportError(csv.where_header() + "column 1 is '" + (header.empty() ? "" : header[0]) +
                      "'; allowed: time_s, then " + std::string(what));
  std::vector<std::string> names;
  std::map<std::string, std::size_t> seen;
  for (std::size_t c = 1; c < header.size(); ++c) {
    std::string name = header[c];
    if (!unit_suffix.empty() && name.ends_with(unit_suffix)) name.resize(name.size() - unit_suffix.size());
    if (name.empty() || !seen.emplace(name, c).second)
      throw ReportError(csv.where_header() + "column " + std::to_string(c + 1) + " '" + header[c] +
                        "' is empty or repeated; allowed: time_s, then " + std::string(what) + ", each once");
    names.push_back(std::move(name));
  }
  if (names.empty()) throw ReportError(csv.where_header() + "no channels; allowed: time_s, then " + std::string(what));
  return names;
}

// Such a table sampled at the frame times: each frame takes the record whose
// time is nearest (the earlier one on a tie), so its columns line up with the
// 3D view's frames. `take` gets each frame's record (time first) in frame
// order; the return value is the number of records.
std::size_t sample_at_frames(NumericTable& csv, const std::vector<double>& frame_times,
                             const std::function<void(std::span<const double>)>& take) {
  std::vector<double> previous, current;
  std::size_t frame = 0, records = 0;
  while (csv.next(current)) {
    const double t = current[0];
    if (records > 0) check_time_order(csv, previous[0], t);
    // Frames up to this record's time lie between the previous record and this one.
    while (frame < frame_times.size() && frame_times[frame] <= t) {
      const bool take_current = records == 0 || t - frame_times[frame] < frame_times[frame] - previous[0];
      take(take_current ? current : previous);
      ++frame;
    }
    previous.swap(current);
    ++records;
  }
  if (records == 0)
    throw ReportError(csv.where_first() + "no records; allowed: one record per neural step after the header");
  for (; frame < frame_times.size(); ++frame) take(previous);
  return records;
}

// Channels of one kind, frame by frame: `walk` calls its visitor with each
// frame's values, in the page's channel order.
using ChannelWalk = std::function<void(const std::function<void(std::span<const double>)>&)>;

// Channels of one kind encoded for the page: uint16 between the overall
// minimum and maximum, frame-major. The walk runs twice: for the range, then
// to write.
json encode_channels(PageData& page, const ChannelWalk& walk) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  walk([&](std::span<const double> values) {
    for (const double v : values) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  });
  if (lo > hi) lo = hi = 0.0;
  return {{"encoding", "uint16"}, {"min", lo}, {"max", hi}, {"data", page.stream([walk, lo, hi](Base64Writer& w) {
            walk([&](std::span<const double> values) {
              for (const double v : values) w.quantised(v, lo, hi);
            });
          })}};
}

json encode_times(const std::vector<double>& times) {
  std::vector<std::uint8_t> bytes;
  bytes.reserve(8 * times.size());
  for (const double t : times) {
    const auto bits = std::bit_cast<std::uint64_t>(t);
    for (int b = 0; b < 8; ++b) bytes.push_back(static_cast<std::uint8_t>(bits >> (8 * b)));
  }
  return {{"encoding", "float64"}, {"data", base64_encode(bytes)}};
}

// The kept frames' node positions, quantised within their bounding box.
json encode_positions(PageData& page, const std::function<void(const KeptRow&)>& walk) {
  std::array<double, 3> lo{}, hi{};
  for (int axis = 0; axis < 3; ++axis) {
    lo[axis] = std::numeric_limits<double>::infinity();
    hi[axis] = -std::numeric_limits<double>::infinity();
  }
  walk([&](std::span<const double> x) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      lo[i % 3] = std::min(lo[i % 3], x[i]);
      hi[i % 3] = std::max(hi[i % 3], x[i]);
    }
  });
  return {{"encoding", "uint16-box"}, {"unit", "m"}, {"min", lo}, {"max", hi},
          {"data", page.stream([walk, lo, hi](Base64Writer& w) {
             walk([&](std::span<const double> x) {
               for (std::size_t i = 0; i < x.size(); ++i) w.quantised(x[i], lo[i % 3], hi[i % 3]);
             });
           })}};
}

const char* quadrant_name(physics::Quadrant q) {
  switch (q) {
    case physics::Quadrant::dl: return "DL";
    case physics::Quadrant::dr: return "DR";
    case physics::Quadrant::vl: return "VL";
    case physics::Quadrant::vr: return "VR";
    case physics::Quadrant::none: break;
  }
  return "";
}

// The 95 muscles' theta at the frames: from muscles.csv (a neural run: the
// engine's theta), else recomputed from the sine driver of the scene (what the
// body received), else nothing.
json muscle_data(PageData& page, const fs::path& run_dir, const scene::Scene& scene, const Frames& frames) {
  const auto& names = anatomy::muscle_names();
  json out;
  ChannelWalk walk;
  const TableSource source{run_dir, "muscles"};
  if (source.exists()) {
    const std::unique_ptr<NumericTable> table = source.open();
    const NumericTable& csv = *table;
    const std::string what = "the 95 body-wall muscles by name (MDL01..24, MDR01..24, MVL01..23, MVR01..24)";
    // Columns by name, checked before the records are read.
    const auto& header = csv.header();
    std::vector<std::size_t> column_of(anatomy::kMuscleCount, 0);
    channel_names(csv, "", what);
    for (std::size_t c = 1; c < header.size(); ++c) {
      const int m = anatomy::muscle_index(header[c]);
      if (m < 0)
        throw ReportError(csv.where_header() + "column " + std::to_string(c + 1) + " '" + header[c] +
                          "' is not a body-wall muscle; allowed: time_s, then " + what);
      column_of[static_cast<std::size_t>(m)] = c;
    }
    for (int m = 0; m < anatomy::kMuscleCount; ++m)
      if (column_of[static_cast<std::size_t>(m)] == 0)
        throw ReportError(csv.where_header() + "no column " + names[static_cast<std::size_t>(m)] +
                          "; allowed: time_s, then " + what);
    walk = [source, column_of, &frames](const std::function<void(std::span<const double>)>& visit) {
      const std::unique_ptr<NumericTable> table = source.open();
      std::vector<double> theta(anatomy::kMuscleCount);
      sample_at_frames(*table, frames.times, [&](std::span<const double> record) {
        for (std::size_t m = 0; m < theta.size(); ++m) theta[m] = record[column_of[m]];
        visit(theta);
      });
    };
    out["source"] = source.label();
    out["quantity"] = "engine theta (the body receives muscle_gain x theta one neural step later)";
  } else if (!scene.neural.enabled) {
    walk = [&scene, &frames](const std::function<void(std::span<const double>)>& visit) {
      for (const double t : frames.times) {
        const physics::VecX theta = physics::sine_theta(scene.driver, t);
        visit(std::span<const double>(theta.data(), static_cast<std::size_t>(theta.size())));
      }
    };
    out["source"] = "sine driver";
    out["quantity"] = "theta of the sine driver (seed eq. 7), recomputed from scene.resolved.json";
  } else {
    return nullptr;
  }
  out["names"] = names;
  json quadrants = json::array(), numbers = json::array();
  for (int m = 0; m < anatomy::kMuscleCount; ++m) {
    quadrants.push_back(quadrant_name(anatomy::muscle_quadrant(m)));
    numbers.push_back(anatomy::muscle_number(m));
  }
  out["quadrants"] = quadrants;
  out["numbers"] = numbers;
  out["values"] = encode_channels(page, walk);
  return out;
}

json neuron_data(PageData& page, const fs::path& run_dir, const Frames& frames) {
  const TableSource source{run_dir, "neurons"};
  if (!source.exists()) return nullptr;
  const std::unique_ptr<NumericTable> table = source.open();
  const NumericTable& csv = *table;
  // A circuit with every neuron ablated still runs; its page has no neuron panel.
  if (csv.header().size() == 1 && csv.header()[0] == "time_s") return nullptr;
  const std::vector<std::string> all = channel_names(csv, "_mV", "V (mV) of each neuron, as NAME_mV");
  // Grouped by class, the classes in order of first appearance, each class's
  // neurons in file order.
  std::vector<std::string> classes;
  std::map<std::string, std::vector<std::size_t>> members;
  for (std::size_t n = 0; n < all.size(); ++n) {
    std::string c = anatomy::neuron_class(all[n]);
    auto [it, fresh] = members.try_emplace(c);
    if (fresh) classes.push_back(c);
    it->second.push_back(n);
  }
  std::vector<std::size_t> order;
  json names = json::array(), class_of = json::array();
  for (const std::string& c : classes)
    for (const std::size_t n : members[c]) {
      order.push_back(n);
      names.push_back(all[n]);
      class_of.push_back(c);
    }
  std::size_t records = 0;
  const ChannelWalk walk = [source, order, &frames, &records](const std::function<void(std::span<const double>)>& visit) {
    const std::unique_ptr<NumericTable> table = source.open();
    std::vector<double> values(order.size());
    records = sample_at_frames(*table, frames.times, [&](std::span<const double> record) {
      for (std::size_t i = 0; i < order.size(); ++i) values[i] = record[1 + order[i]];
      visit(values);
    });
  };
  json values = encode_channels(page, walk);
  return {{"source", source.label()}, {"unit", "mV"}, {"names", names}, {"classes", class_of},
          {"records", records}, {"values", values}};
}

// stimuli.csv (optional; written by scenes with stimuli): time_s and the
// stimulus's kind (a column `kind`, or `type` as lockworm run names it), then
// any columns, kept as text. x_mm, y_mm, when present, place the source on the
// plate.
// The stimuli table as text fields: stimuli.csv, or the dataset /stimuli of
// run.h5 (its cells as the CSV writes them; a record's "line" is its row).
neural::CsvTable read_stimuli(const TableSource& source) {
  if (!source.hdf5()) return neural::read_csv(source.run_dir / (source.name + ".csv"));
  try {
    const run::Hdf5File file = run::Hdf5File::open(source.run_dir / kHdf5File);
    run::Hdf5TableReader reader(file, source.name);
    neural::CsvTable table;
    table.source = reader.where();
    for (const run::Column& c : reader.columns()) table.header.push_back(c.name);
    neural::CsvRecord record;
    while (reader.next_text(record.fields)) {
      ++record.line;
      table.records.push_back(record);
    }
    return table;
  } catch (const run::OutputError& e) {
    throw ReportError(e.what());
  }
}

json stimulus_data(const fs::path& run_dir, double sim_seconds) {
  const TableSource source{run_dir, "stimuli"};
  json out = json::array();
  if (!source.exists()) return out;
  try {
    const neural::CsvTable table = read_stimuli(source);
    const std::size_t time_column = table.columns({"time_s"})[0];
    const auto named = [&](std::string_view name) { return std::find(table.header.begin(), table.header.end(), name); };
    const auto kind_it = named("kind") != table.header.end() ? named("kind") : named("type");
    if (kind_it == table.header.end())
      throw ReportError(table.source + ":1: header has no column 'kind' (or 'type'); allowed: a header naming "
                        "time_s and kind (or type), then any columns");
    const auto kind_column = static_cast<std::size_t>(kind_it - table.header.begin());
    for (const neural::CsvRecord& record : table.records) {
      const std::string& time_text = record.fields[time_column];
      double t = 0.0;
      const auto [stop, ec] = std::from_chars(time_text.data(), time_text.data() + time_text.size(), t);
      const double limit = sim_seconds * (1.0 + 1e-9) + 1e-12;
      if (time_text.empty() || ec != std::errc() || stop != time_text.data() + time_text.size() || !std::isfinite(t) ||
          t < 0.0 || t > limit)
        throw ReportError(table.where(record) + "time_s '" + time_text + "' is not allowed; allowed: a number 0.." +
                          number_text(sim_seconds) + " (the run's simulated seconds)");
      const std::string& kind = record.fields[kind_column];
      if (kind.empty())
        throw ReportError(table.where(record) + table.header[kind_column] + " is empty; allowed: a name such as touch");
      json fields = json::object();
      for (std::size_t c = 0; c < table.header.size(); ++c)
        if (c != time_column && c != kind_column) fields[table.header[c]] = record.fields[c];
      out.push_back({{"time_s", t}, {"kind", kind}, {"fields", fields}});
    }
  } catch (const neural::CsvError& e) {
    throw ReportError(e.what());
  }
  return out;
}

std::string html_escape(std::string_view text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// JSON inside a <script> element: no "</script>" or "<!--" may appear, and
// '<' only occurs inside strings, where \u003c means the same.
std::string script_safe_json(const json& data) {
  const std::string text = data.dump(-1, ' ', false, json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '<')
      out += "\\u003c";
    else
      out += c;
  }
  return out;
}

}  // namespace

std::vector<std::size_t> playback_rows(std::size_t recorded_rows, double sim_seconds) {
  std::vector<std::size_t> rows;
  if (recorded_rows == 0) return rows;
  const double wanted = std::ceil(std::max(0.0, sim_seconds) * kPlaybackFramesPerSecond - 1e-9);
  const auto frames =
      std::clamp(static_cast<std::size_t>(std::min(wanted, 1e9)), kMinPlaybackFrames, kMaxPlaybackFrames);
  // Intervals between kept rows; frames - 1 of them at most.
  const std::size_t intervals = recorded_rows - 1;
  const std::size_t stride = std::max<std::size_t>(1, (intervals + frames - 2) / (frames - 1));
  for (std::size_t i = 0; i < recorded_rows; i += stride) rows.push_back(i);
  if (rows.back() != recorded_rows - 1) rows.push_back(recorded_rows - 1);
  return rows;
}

std::string base64_encode(std::span<const std::uint8_t> bytes) {
  std::ostringstream out;
  Base64Writer w(out);
  for (const std::uint8_t b : bytes) w.byte(b);
  w.finish();
  return out.str();
}

void append_quantised(std::vector<std::uint8_t>& out, double value, double lo, double hi) {
  const std::uint16_t bits = quantise(value, lo, hi);
  out.push_back(static_cast<std::uint8_t>(bits & 0xff));
  out.push_back(static_cast<std::uint8_t>(bits >> 8));
}

void render_report(const fs::path& run_dir, std::ostream& out) {
  const SummaryFile summary = read_summary(run_dir / "summary.json");
  scene::Scene scene;
  try {
    scene = scene::load_scene(run_dir / "scene.resolved.json");
  } catch (const scene::SceneError& e) {
    throw ReportError(e.what());
  }
  const physics::Model model = physics::Model::worm(scene.physics);
  const physics::Geometry& geometry = model.geometry();
  const TableSource trajectory{run_dir, "trajectory"};
  const Frames frames = read_trajectory(trajectory, model.node_count(), summary, [](std::span<const double>) {});
  // Each walk reads the trajectory again and hands on the kept rows.
  const auto walk_positions = [&](const KeptRow& kept) {
    read_trajectory(trajectory, model.node_count(), summary, kept);
  };
  const ChannelWalk walk_curvature = [&](const std::function<void(std::span<const double>)>& visit) {
    walk_positions([&](std::span<const double> x) {
      const physics::VecX positions = Eigen::Map<const physics::VecX>(x.data(), static_cast<Eigen::Index>(x.size()));
      visit(analysis::side_curvature(model, positions, scene.pose.side, scene.physics.body.length));
    });
  };

  PageData page;
  json data;
  data["format"] = 1;
  std::string title = run_dir.filename().string();
  if (const auto it = summary.document.find("scene"); it != summary.document.end() && it->is_string())
    title = fs::path(it->get<std::string>()).filename().string();
  data["title"] = title;
  data["summary"] = summary.document;
  data["scene"] = scene.resolved;
  data["body"] = {{"nodes", model.node_count()},
                  {"rings", geometry.rings},
                  {"surface_nodes_per_ring", geometry.surface_nodes_per_ring},
                  {"length_m", scene.physics.body.length},
                  {"radius_m", scene.physics.body.radius},
                  {"lying_on", physics::to_string(scene.pose.side)},
                  {"heading_rad", scene.pose.heading}};
  data["frames"] = {{"count", frames.times.size()},
                    {"recorded", frames.recorded_rows},
                    {"stride", frames.stride},
                    {"time_s", encode_times(frames.times)},
                    {"positions", encode_positions(page, walk_positions)}};
  data["kymograph"] = {{"quantity", "midline curvature x body length at each ring, head first (analysis/gait.hpp "
                                    "side_curvature): + towards the body side that faces along the floor"},
                       {"rings", geometry.rings.size()},
                       {"values", encode_channels(page, walk_curvature)}};
  data["muscles"] = muscle_data(page, run_dir, scene, frames);
  data["neurons"] = neuron_data(page, run_dir, frames);
  data["stimuli"] = stimulus_data(run_dir, summary.sim_seconds);
  data["driver"] = scene.neural.enabled ? "neural" : "sine";

  out << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  out << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  // The page reaches nothing outside itself.
  out << "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; script-src 'unsafe-inline'; "
         "style-src 'unsafe-inline'; img-src data: blob:\">\n";
  out << "<title>lockworm report: " << html_escape(title) << "</title>\n</head>\n<body>\n";
  out << "<noscript>This report needs JavaScript (it runs from this file alone, with no network).</noscript>\n";
  out << "<script id=\"lockworm-data\" type=\"application/json\">";
  page.write(out, script_safe_json(data));
  out << "</script>\n";
  out << "<script>" << detail::page_script() << "</script>\n</body>\n</html>\n";
}

std::string render_report(const fs::path& run_dir) {
  std::ostringstream out;
  render_report(run_dir, out);
  return out.str();
}

void write_report(const fs::path& run_dir, const fs::path& html_path) {
  try {
    run::PendingPath page(html_path);
    std::ofstream out(page.partial(), std::ios::binary);
    if (!out) throw ReportError(page.partial().string() + ": cannot be written");
    render_report(run_dir, out);
    out.close();
    if (!out) throw ReportError(page.partial().string() + ": write failed (disk full?)");
    page.commit();
  } catch (const run::FileWriteError& e) {
    throw ReportError(e.what());
  }
}

}  // namespace lockworm::report
