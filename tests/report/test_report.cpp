// The report's data against the run's own files: the page's embedded JSON is
// taken apart here with an independent base64 decoder and compared with the
// CSV values as the project's RFC 4180 reader (bridge/csv.hpp) reads them,
// and with the sine driver recomputed from the scene. Also the decimation
// rule, the messages for malformed input, and runs without neurons.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "neural/csv.hpp"
#include "run/run.hpp"
#include "scene/scene.hpp"
#include "physics/body.hpp"
#include "physics/model.hpp"
#include "physics/sine_driver.hpp"
#include "report/report.hpp"
#include "anatomy/neurons.hpp"
#include "anatomy/neurons.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using lockworm::report::ReportError;

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary | std::ios::trunc) << text;
}

// Decoding as RFC 4648 describes it, written apart from the encoder.
std::vector<std::uint8_t> base64_decode(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<std::uint8_t> out;
  std::uint32_t buffer = 0;
  int bits = 0;
  for (const char c : text) {
    if (c == '=') break;
    const auto v = alphabet.find(c);
    EXPECT_NE(v, std::string::npos) << "not base64: " << c;
    buffer = (buffer << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((buffer >> bits) & 0xff));
    }
  }
  return out;
}

std::vector<double> decode_uint16(const json& channel) {
  const auto bytes = base64_decode(channel["data"].get<std::string>());
  const double lo = channel["min"].get<double>(), hi = channel["max"].get<double>();
  std::vector<double> out;
  for (std::size_t i = 0; i + 1 < bytes.size(); i += 2)
    out.push_back(lo + (bytes[i] | (bytes[i + 1] << 8)) * (hi - lo) / 65535.0);
  return out;
}

// Positions: x, y, z of every node, each axis between its own min and max.
std::vector<double> decode_positions(const json& channel) {
  const auto bytes = base64_decode(channel["data"].get<std::string>());
  std::vector<double> out;
  for (std::size_t i = 0; i + 1 < bytes.size(); i += 2) {
    const std::size_t axis = out.size() % 3;
    const double lo = channel["min"][axis].get<double>(), hi = channel["max"][axis].get<double>();
    out.push_back(lo + (bytes[i] | (bytes[i + 1] << 8)) * (hi - lo) / 65535.0);
  }
  return out;
}

std::vector<double> decode_float64(const json& channel) {
  const auto bytes = base64_decode(channel["data"].get<std::string>());
  std::vector<double> out;
  for (std::size_t i = 0; i + 8 <= bytes.size(); i += 8) {
    std::uint64_t bits = 0;
    for (int b = 7; b >= 0; --b) bits = (bits << 8) | bytes[i + static_cast<std::size_t>(b)];
    out.push_back(std::bit_cast<double>(bits));
  }
  return out;
}

// The JSON inside the page's data element.
json embedded_data(const std::string& html) {
  const std::string open = "<script id=\"lockworm-data\" type=\"application/json\">";
  const auto from = html.find(open);
  EXPECT_NE(from, std::string::npos);
  const auto to = html.find("</script>", from);
  return json::parse(html.substr(from + open.size(), to - from - open.size()));
}

std::vector<std::vector<double>> csv_numbers(const fs::path& file) {
  const auto table = lockworm::neural::read_csv(file);
  std::vector<std::vector<double>> rows;
  for (const auto& r : table.records) {
    std::vector<double> row;
    for (const auto& f : r.fields) row.push_back(std::stod(f));
    rows.push_back(row);
  }
  return rows;
}

// What ReportError says for a run folder.
std::string report_error(const fs::path& dir) {
  try {
    lockworm::report::render_report(dir);
  } catch (const ReportError& e) {
    return e.what();
  }
  return "(no error)";
}

class Report : public ::testing::Test {
 protected:
  static inline fs::path root;
  static inline fs::path sine_run;
  static inline fs::path neural_run;

  static void SetUpTestSuite() {
    root = fs::temp_directory_path() / ("lockworm-test-report-" + std::to_string(::getpid()));
    fs::remove_all(root);
    fs::create_directories(root);
    sine_run = root / "sine";
    neural_run = root / "neural";
    const auto sine = lockworm::scene::parse_scene(
        json::parse(R"({"worm": {"rings": 13}, "run": {"duration_s": 0.05, "trajectory_every": 5}})"), "sine.json");
    lockworm::run::RunOptions with_report;
    with_report.before_commit = [](const fs::path& staging) {
      lockworm::report::write_report(staging, staging / "report.html");
    };
    lockworm::run::run_scene(sine, sine_run, with_report);
    const auto neural = lockworm::scene::parse_scene(json::parse(R"({"worm": {"rings": 13, "lying_on": "left"},
        "driver": {"type": "neural", "circuit": "motor-circuit", "backend": "hls"},
        "run": {"duration_s": 0.05, "trajectory_every": 10}})"),
                                                      "neural.json");
    lockworm::run::run_scene(neural, neural_run, with_report);
  }
  static void TearDownTestSuite() { fs::remove_all(root); }

  // A copy of a run folder to break.
  fs::path copy_of(const fs::path& run, const std::string& name) {
    const fs::path dir = root / name;
    fs::remove_all(dir);
    fs::copy(run, dir, fs::copy_options::recursive);
    fs::remove(dir / "report.html");
    return dir;
  }

  // Replaces line `line` (1-based) of a file.
  static void replace_line(const fs::path& file, int line, const std::string& text) {
    std::istringstream in(read_text(file));
    std::string out, l;
    for (int n = 1; std::getline(in, l); ++n) out += (n == line ? text : l) + "\n";
    write_text(file, out);
  }
};

TEST_F(Report, PositionsAndTimesRoundTripTheTrajectoryCsv) {
  const json data = embedded_data(read_text(sine_run / "report.html"));
  const auto rows = csv_numbers(sine_run / "trajectory.csv");
  ASSERT_EQ(rows.size(), 11u);  // 50 steps, every 5, and the initial state
  ASSERT_EQ(data["frames"]["count"], 11);  // a short run keeps every frame
  const auto times = decode_float64(data["frames"]["time_s"]);
  const auto positions = decode_positions(data["frames"]["positions"]);
  const int nodes = data["body"]["nodes"];
  ASSERT_EQ(nodes, 52);
  ASSERT_EQ(positions.size(), rows.size() * 3 * 52);
  const json& box = data["frames"]["positions"];
  for (int axis = 0; axis < 3; ++axis) {
    double lo = 1e300, hi = -1e300;
    for (const auto& r : rows)
      for (int n = 0; n < nodes; ++n) {
        lo = std::min(lo, r[1 + 3 * n + axis]);
        hi = std::max(hi, r[1 + 3 * n + axis]);
      }
    EXPECT_EQ(box["min"][axis].get<double>(), lo);
    EXPECT_EQ(box["max"][axis].get<double>(), hi);
  }
  for (std::size_t f = 0; f < rows.size(); ++f) {
    EXPECT_EQ(times[f], rows[f][0]);
    for (int i = 0; i < 3 * nodes; ++i) {
      const int axis = i % 3;
      const double step = (box["max"][axis].get<double>() - box["min"][axis].get<double>()) / 65535.0;
      EXPECT_NEAR(positions[f * 3 * nodes + static_cast<std::size_t>(i)], rows[f][1 + static_cast<std::size_t>(i)],
                  0.5 * step + 1e-15)
          << "frame " << f << " value " << i;
    }
  }
}

TEST_F(Report, RingsAndMusclesComeFromTheBodyModel) {
  const json data = embedded_data(read_text(sine_run / "report.html"));
  const auto scene = lockworm::scene::load_scene(sine_run / "scene.resolved.json");
  const auto model = lockworm::physics::Model::worm(scene.physics);
  EXPECT_EQ(data["body"]["rings"], json(model.geometry().rings));
  EXPECT_EQ(data["body"]["surface_nodes_per_ring"], 4);
  EXPECT_EQ(data["body"]["lying_on"], "ventral");
  EXPECT_EQ(data["muscles"]["names"], json(lockworm::anatomy::muscle_names()));
  EXPECT_EQ(data["muscles"]["quadrants"][0], "DL");
  EXPECT_EQ(data["muscles"]["quadrants"][94], "VR");
  EXPECT_EQ(data["muscles"]["numbers"][70], 23);  // MVL23, the last ventral-left muscle
}

TEST_F(Report, SineRunMusclesAreTheDriverThetaAndNeuronsAreAbsent) {
  const json data = embedded_data(read_text(sine_run / "report.html"));
  EXPECT_TRUE(data["neurons"].is_null());
  EXPECT_EQ(data["driver"], "sine");
  ASSERT_EQ(data["muscles"]["source"], "sine driver");
  const auto scene = lockworm::scene::load_scene(sine_run / "scene.resolved.json");
  const auto times = decode_float64(data["frames"]["time_s"]);
  const auto theta = decode_uint16(data["muscles"]["values"]);
  ASSERT_EQ(theta.size(), times.size() * 95);
  const double step = data["muscles"]["values"]["max"].get<double>() / 65535.0;
  for (std::size_t f = 0; f < times.size(); ++f) {
    const auto expected = lockworm::physics::sine_theta(scene.driver, times[f]);
    for (int m = 0; m < 95; ++m)
      EXPECT_NEAR(theta[f * 95 + static_cast<std::size_t>(m)], expected[m], 0.5 * step + 1e-9);
  }
}

TEST_F(Report, NeuralChannelsAreTheCsvRecordsNearestEachFrame) {
  const json data = embedded_data(read_text(neural_run / "report.html"));
  const auto times = decode_float64(data["frames"]["time_s"]);
  const auto neuron_table = lockworm::neural::read_csv(neural_run / "neurons.csv");
  const auto neuron_rows = csv_numbers(neural_run / "neurons.csv");
  const auto muscle_rows = csv_numbers(neural_run / "muscles.csv");
  ASSERT_EQ(neuron_rows.size(), 50u);
  const json& neurons = data["neurons"];
  ASSERT_TRUE(neurons.is_object());
  const std::size_t count = neurons["names"].size();
  ASSERT_EQ(count, neuron_table.header.size() - 1);
  const auto v = decode_uint16(neurons["values"]);
  const double v_step = (neurons["values"]["max"].get<double>() - neurons["values"]["min"].get<double>()) / 65535.0;
  const auto theta = decode_uint16(data["muscles"]["values"]);
  const json& theta_range = data["muscles"]["values"];
  const double theta_step = (theta_range["max"].get<double>() - theta_range["min"].get<double>()) / 65535.0;
  EXPECT_EQ(data["muscles"]["source"], "muscles.csv");
  for (std::size_t f = 0; f < times.size(); ++f) {
    // The record nearest in time (brute force), the earlier on a tie.
    std::size_t best = 0;
    for (std::size_t r = 1; r < neuron_rows.size(); ++r)
      if (std::abs(neuron_rows[r][0] - times[f]) < std::abs(neuron_rows[best][0] - times[f])) best = r;
    for (std::size_t i = 0; i < count; ++i) {
      const std::string name = neurons["names"][i];
      const auto& header = neuron_table.header;
      const auto column =
          static_cast<std::size_t>(std::find(header.begin(), header.end(), name + "_mV") - header.begin());
      ASSERT_LT(column, neuron_table.header.size()) << name;
      EXPECT_NEAR(v[f * count + i], neuron_rows[best][column], 0.5 * v_step + 1e-9) << name << " frame " << f;
    }
    for (std::size_t m = 0; m < 95; ++m)
      EXPECT_NEAR(theta[f * 95 + m], muscle_rows[best][1 + m], 0.5 * theta_step + 1e-12);
  }
  // Grouped by class: each class's rows together, the classes in the order
  // they first appear in the file, the neurons of a class in file order.
  std::vector<std::string> file_order;  // names without _mV
  for (std::size_t c = 1; c < neuron_table.header.size(); ++c)
    file_order.push_back(neuron_table.header[c].substr(0, neuron_table.header[c].size() - 3));
  std::vector<std::string> classes;
  for (const std::string& name : file_order) {
    const std::string k = lockworm::anatomy::neuron_class(name);
    if (std::find(classes.begin(), classes.end(), k) == classes.end()) classes.push_back(k);
  }
  std::vector<std::string> expected_names;
  for (const std::string& k : classes)
    for (const std::string& name : file_order)
      if (lockworm::anatomy::neuron_class(name) == k) expected_names.push_back(name);
  EXPECT_EQ(neurons["names"], json(expected_names));
  for (std::size_t i = 0; i < count; ++i)
    EXPECT_EQ(neurons["classes"][i], lockworm::anatomy::neuron_class(neurons["names"][i].get<std::string>()));
  // The motor circuit interleaves classes unit by unit (DB_u1, VB_u1, ...), so
  // grouping changes the order.
  EXPECT_NE(expected_names, file_order);
}

TEST_F(Report, MissingNeuronOrMuscleFilesLeaveTheirPanelsEmpty) {
  const fs::path no_neurons = copy_of(neural_run, "no-neurons");
  fs::remove(no_neurons / "neurons.csv");
  json data = embedded_data(lockworm::report::render_report(no_neurons));
  EXPECT_TRUE(data["neurons"].is_null());
  EXPECT_EQ(data["muscles"]["source"], "muscles.csv");
  fs::remove(no_neurons / "muscles.csv");
  data = embedded_data(lockworm::report::render_report(no_neurons));
  EXPECT_TRUE(data["muscles"].is_null());  // a neural run's theta cannot be recomputed
  EXPECT_EQ(data["frames"]["count"], 6);
}

TEST_F(Report, RunWritesTheSameBytesAsARebuild) {
  const fs::path rebuilt = root / "rebuilt.html";
  lockworm::report::write_report(sine_run, rebuilt);
  EXPECT_EQ(read_text(rebuilt), read_text(sine_run / "report.html"));
  EXPECT_FALSE(fs::exists(root / "rebuilt.html.partial"));
  lockworm::report::write_report(sine_run, rebuilt);
  EXPECT_EQ(read_text(rebuilt), read_text(sine_run / "report.html"));
}

TEST_F(Report, PageIsSelfContained) {
  const std::string html = read_text(neural_run / "report.html");
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_NE(html.find("Content-Security-Policy\" content=\"default-src 'none'"), std::string::npos);
  // One data element and one script: the page's code is in the program.
  const auto first = html.find("<script>");
  ASSERT_NE(first, std::string::npos);
  EXPECT_EQ(html.find("<script>", first + 1), std::string::npos);
  EXPECT_GT(html.size() - first, 100000u);  // three.js and the page's code
  EXPECT_NE(html.find("lockwormReport", first), std::string::npos);
}

TEST_F(Report, StimuliAreEmbeddedWithTheirFields) {
  const fs::path dir = copy_of(sine_run, "stimuli");
  write_text(dir / "stimuli.csv",
             "time_s,kind,x_mm,y_mm,note\n0.01,touch,0.2,0,\"anterior, gentle\"\n0.04,odour,1,-1,\n");
  const json data = embedded_data(lockworm::report::render_report(dir));
  ASSERT_EQ(data["stimuli"].size(), 2u);
  EXPECT_EQ(data["stimuli"][0]["time_s"], 0.01);
  EXPECT_EQ(data["stimuli"][0]["kind"], "touch");
  EXPECT_EQ(data["stimuli"][0]["fields"]["note"], "anterior, gentle");
  EXPECT_EQ(data["stimuli"][1]["fields"]["x_mm"], "1");
  EXPECT_TRUE(embedded_data(read_text(sine_run / "report.html"))["stimuli"].empty());
  // The touch log lockworm run writes names the kind `type`.
  write_text(dir / "stimuli.csv",
             "time_s,stimulus,type,event,position,anterior_uN,posterior_uN\n0.02,0,touch,on,0.1,1,0\n");
  const json touch = embedded_data(lockworm::report::render_report(dir));
  ASSERT_EQ(touch["stimuli"].size(), 1u);
  EXPECT_EQ(touch["stimuli"][0]["kind"], "touch");
  EXPECT_EQ(touch["stimuli"][0]["fields"]["event"], "on");
  EXPECT_FALSE(touch["stimuli"][0]["fields"].contains("type"));
}

TEST(PlaybackRows, ShortRunsKeepEveryRecordedFrame) {
  const auto rows = lockworm::report::playback_rows(11, 0.05);
  ASSERT_EQ(rows.size(), 11u);
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(rows[i], i);
}

TEST(PlaybackRows, ASixtySecondRunKeepsAboutThirtyFramesPerSecond) {
  // 60 s at 100 recorded frames per second: 1800 frames wanted, so every 4th
  // of the 6000 intervals (25 frames per simulated second).
  const auto rows = lockworm::report::playback_rows(6001, 60.0);
  ASSERT_EQ(rows.size(), 1501u);
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(rows[i], 4 * i);
}

TEST(PlaybackRows, TheLastRecordIsKeptWhenItFallsBetweenStrides) {
  const auto rows = lockworm::report::playback_rows(6003, 60.02);
  EXPECT_EQ(rows.front(), 0u);
  EXPECT_EQ(rows.back(), 6002u);
  for (std::size_t i = 1; i + 1 < rows.size(); ++i) EXPECT_EQ(rows[i] - rows[i - 1], rows[1]);
  EXPECT_LE(rows.size(), static_cast<std::size_t>(std::ceil(60.02 * lockworm::report::kPlaybackFramesPerSecond)) + 1);
}

TEST(PlaybackRows, FrameCountStaysWithinItsBounds) {
  EXPECT_EQ(lockworm::report::playback_rows(401, 4.0).size(), 201u);  // kMinPlaybackFrames wins over 30/s
  EXPECT_LE(lockworm::report::playback_rows(1000001, 10000.0).size(), lockworm::report::kMaxPlaybackFrames);
  EXPECT_EQ(lockworm::report::playback_rows(1, 0.0).size(), 1u);
  EXPECT_TRUE(lockworm::report::playback_rows(0, 0.0).empty());
}

TEST_F(Report, LongerRunsAreDecimatedToTheKeptRecords) {
  // 600 recorded intervals of a synthetic 6 s run of the 13-ring body: the
  // page keeps every 3rd record (240 frames at least wanted).
  const fs::path dir = copy_of(sine_run, "long");
  json summary = json::parse(read_text(dir / "summary.json"));
  summary["steps"] = 6000;
  summary["sim_seconds"] = 6.0;
  summary["trajectory"]["every_steps"] = 10;
  write_text(dir / "summary.json", summary.dump(2));
  const auto rows = csv_numbers(dir / "trajectory.csv");
  const std::string original = read_text(dir / "trajectory.csv");
  std::ostringstream csv;
  csv << std::setprecision(17) << original.substr(0, original.find('\n') + 1);
  for (int r = 0; r <= 600; ++r) {
    csv << 0.01 * r;
    for (std::size_t i = 1; i < rows[0].size(); ++i) csv << ',' << rows[0][i] + 1e-6 * r * (i % 3 == 1);
    csv << '\n';
  }
  write_text(dir / "trajectory.csv", csv.str());
  const json data = embedded_data(lockworm::report::render_report(dir));
  const auto expected = lockworm::report::playback_rows(601, 6.0);
  ASSERT_EQ(data["frames"]["count"], expected.size());
  EXPECT_EQ(data["frames"]["stride"], 3);
  const auto times = decode_float64(data["frames"]["time_s"]);
  for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_DOUBLE_EQ(times[k], 0.01 * static_cast<double>(expected[k]));
  const auto positions = decode_positions(data["frames"]["positions"]);
  const std::size_t per_frame = rows[0].size() - 1;
  // Node 0's x moves by 1e-6 m per record; two values each within half a
  // quantisation step.
  const json& box = data["frames"]["positions"];
  const double step = (box["max"][0].get<double>() - box["min"][0].get<double>()) / 65535.0;
  EXPECT_NEAR(positions[per_frame * 10] - positions[0], 1e-6 * static_cast<double>(expected[10]), step);
}

// run.format "hdf5": the same scene with its tables in run.h5 gives a page
// with the same data as from the CSV tables, to within the CSV's 9 digits
// and one quantisation step.
TEST_F(Report, AnHdf5RunGivesTheCsvRunsPage) {
  const auto neural = lockworm::scene::parse_scene(json::parse(R"({"worm": {"rings": 13, "lying_on": "left"},
      "driver": {"type": "neural", "circuit": "motor-circuit", "backend": "hls"},
      "run": {"duration_s": 0.05, "trajectory_every": 10, "format": "hdf5"}})"),
                                                    "neural.json");
  const fs::path h5_run = root / "neural-h5";
  lockworm::run::run_scene(neural, h5_run);
  ASSERT_TRUE(fs::exists(h5_run / "run.h5"));
  ASSERT_FALSE(fs::exists(h5_run / "neurons.csv"));
  const json h5 = embedded_data(lockworm::report::render_report(h5_run));
  const json csv = embedded_data(read_text(neural_run / "report.html"));
  EXPECT_EQ(h5["frames"]["count"], csv["frames"]["count"]);
  EXPECT_EQ(h5["neurons"]["names"], csv["neurons"]["names"]);
  EXPECT_EQ(h5["neurons"]["records"], csv["neurons"]["records"]);
  EXPECT_EQ(h5["neurons"]["source"], "run.h5:/neurons");
  EXPECT_EQ(h5["muscles"]["source"], "run.h5:/muscles");
  const auto near = [](const std::vector<double>& a, const std::vector<double>& b, double tolerance) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (std::abs(a[i] - b[i]) > tolerance) return false;
    return true;
  };
  const auto step = [](const json& values) {
    return (values["max"].get<double>() - values["min"].get<double>()) / 65535.0;
  };
  EXPECT_TRUE(near(decode_float64(h5["frames"]["time_s"]), decode_float64(csv["frames"]["time_s"]), 1e-9));
  for (const char* panel : {"neurons", "muscles"}) {
    const json& a = h5[panel]["values"];
    const json& b = csv[panel]["values"];
    EXPECT_TRUE(near(decode_uint16(a), decode_uint16(b), step(a) + step(b) + 1e-9 * std::abs(b["max"].get<double>())))
        << panel;
  }
  const auto a = decode_positions(h5["frames"]["positions"]), b = decode_positions(csv["frames"]["positions"]);
  // An axis spans about a body length: a step is about 15 nm.
  EXPECT_TRUE(near(a, b, 1e-7)) << "positions within a few quantisation steps";
  // A run.h5 that is not an HDF5 file is named.
  const fs::path broken = copy_of(h5_run, "neural-h5-broken");
  write_text(broken / "run.h5", "not hdf5\n");
  const std::string message = report_error(broken);
  EXPECT_NE(message.find("run.h5: not an HDF5 file"), std::string::npos) << message;
}

TEST_F(Report, MissingFilesAreNamed) {
  for (const std::string file : {"summary.json", "scene.resolved.json", "trajectory.csv"}) {
    const fs::path dir = copy_of(sine_run, "missing");
    fs::remove(dir / file);
    const std::string message = report_error(dir);
    EXPECT_NE(message.find(file), std::string::npos) << message;
    if (file != "scene.resolved.json") {
      EXPECT_NE(message.find("cannot be read"), std::string::npos) << message;
      EXPECT_NE(message.find("a lockworm run folder holds"), std::string::npos) << message;
    }
  }
}

TEST_F(Report, MalformedTrajectoryNamesTheLineAndWhatIsAllowed) {
  const fs::path dir = copy_of(sine_run, "bad-trajectory");
  const fs::path file = dir / "trajectory.csv";
  const std::string good = read_text(file);
  replace_line(file, 5, "0.015,0.1,abc");
  std::string m = report_error(dir);
  EXPECT_NE(m.find("trajectory.csv:5: field 3 (n0_y_m) 'abc' is not allowed; allowed: a finite decimal number"),
            std::string::npos)
      << m;

  write_text(file, good);
  replace_line(file, 7, "0.025,1,2,3");
  m = report_error(dir);
  EXPECT_NE(m.find("trajectory.csv:7: 4 fields; allowed: 157, one per column of the header on line 1"),
            std::string::npos)
      << m;

  write_text(file, good);
  replace_line(file, 4, "0.01,nan");
  m = report_error(dir);
  EXPECT_NE(m.find("trajectory.csv:4: field 2 (n0_x_m) 'nan' is not allowed"), std::string::npos) << m;

  write_text(file, good);
  std::string header = good.substr(0, good.find('\n'));
  header.replace(header.find("n1_x_m"), 6, "n1_q_m");
  replace_line(file, 1, header);
  m = report_error(dir);
  EXPECT_NE(m.find("trajectory.csv:1: column 5 is 'n1_q_m'; allowed: 'n1_x_m'"), std::string::npos) << m;

  write_text(file, good.substr(0, good.rfind('\n', good.size() - 2) + 1));  // the last record cut off
  m = report_error(dir);
  EXPECT_NE(m.find("the file ends after 10 records; allowed: 11 records"), std::string::npos) << m;

  write_text(file, good);
  std::istringstream lines(good);
  std::string l, swapped;
  for (int n = 1; std::getline(lines, l); ++n) swapped += (n == 3 ? "0.05" + l.substr(l.find(',')) : l) + "\n";
  write_text(file, swapped);
  m = report_error(dir);
  EXPECT_NE(m.find("trajectory.csv:4: time_s 0.01 is before the previous record's 0.05; allowed: non-decreasing"),
            std::string::npos)
      << m;
}

TEST_F(Report, MalformedJsonFilesNameTheLine) {
  const fs::path dir = copy_of(sine_run, "bad-json");
  const std::string good = read_text(dir / "summary.json");
  replace_line(dir / "summary.json", 3, "  \"distance_mm\": ,");
  std::string m = report_error(dir);
  EXPECT_NE(m.find("summary.json:3: not valid JSON"), std::string::npos) << m;

  json summary = json::parse(good);
  summary.erase("steps");
  write_text(dir / "summary.json", summary.dump(2));
  m = report_error(dir);
  EXPECT_NE(m.find("summary.json: steps: missing; allowed: an integer >= 0"), std::string::npos) << m;

  summary = json::parse(good);
  summary["trajectory"]["every_steps"] = 0;
  write_text(dir / "summary.json", summary.dump(2));
  m = report_error(dir);
  EXPECT_NE(m.find("trajectory.every_steps: '0' is not allowed; allowed: an integer >= 1"), std::string::npos) << m;
  EXPECT_NE(m.find("summary.json:"), std::string::npos) << m;

  write_text(dir / "summary.json", good);
  json scene = json::parse(read_text(dir / "scene.resolved.json"));
  scene["worm"]["rings"] = 7;
  write_text(dir / "scene.resolved.json", scene.dump(2));
  m = report_error(dir);
  EXPECT_NE(m.find("scene.resolved.json: worm.rings: 7 is out of range; allowed: an integer 13..201"),
            std::string::npos)
      << m;
}

TEST_F(Report, MalformedActivityFilesNameTheLineAndColumn) {
  const fs::path dir = copy_of(neural_run, "bad-activity");
  const std::string neurons = read_text(dir / "neurons.csv");
  replace_line(dir / "neurons.csv", 9, "0.007,-40,oops");
  std::string m = report_error(dir);
  EXPECT_NE(m.find("neurons.csv:9: field 3 (AVA_mV) 'oops' is not allowed; allowed: a finite decimal number"),
            std::string::npos)
      << m;
  write_text(dir / "neurons.csv", neurons);

  std::string header = read_text(dir / "muscles.csv");
  header = header.substr(0, header.find('\n'));
  header.replace(header.find("MDR05"), 5, "MXR05");
  replace_line(dir / "muscles.csv", 1, header);
  m = report_error(dir);
  EXPECT_NE(m.find("muscles.csv:1: column 30 'MXR05' is not a body-wall muscle; allowed: time_s, then the 95"),
            std::string::npos)
      << m;

  write_text(dir / "muscles.csv", "time_s,MDL01\n");
  m = report_error(dir);
  EXPECT_NE(m.find("muscles.csv:1: no column MDL02"), std::string::npos) << m;
}

TEST_F(Report, MalformedStimuliNameTheLine) {
  const fs::path dir = copy_of(sine_run, "bad-stimuli");
  write_text(dir / "stimuli.csv", "time_s,kind\n0.01,touch\nsoon,touch\n");
  std::string m = report_error(dir);
  EXPECT_NE(m.find("stimuli.csv:3: time_s 'soon' is not allowed; allowed: a number 0..0.05"), std::string::npos) << m;
  write_text(dir / "stimuli.csv", "time_s,kind\n1.5,touch\n");
  m = report_error(dir);
  EXPECT_NE(m.find("stimuli.csv:2: time_s '1.5' is not allowed"), std::string::npos) << m;
  write_text(dir / "stimuli.csv", "time,kind\n0.01,touch\n");
  m = report_error(dir);
  EXPECT_NE(m.find("stimuli.csv:1: header has no column 'time_s'"), std::string::npos) << m;
  write_text(dir / "stimuli.csv", "time_s,what\n0.01,touch\n");
  m = report_error(dir);
  EXPECT_NE(m.find("stimuli.csv:1: header has no column 'kind' (or 'type')"), std::string::npos) << m;
  write_text(dir / "stimuli.csv", "time_s,kind\n0.01,\n");
  m = report_error(dir);
  EXPECT_NE(m.find("stimuli.csv:2: kind is empty"), std::string::npos) << m;
}

TEST_F(Report, AFailedWriteLeavesNothingBehind) {
  const fs::path target = root / "no-such-folder" / "report.html";
  EXPECT_THROW(lockworm::report::write_report(sine_run, target), ReportError);
  EXPECT_FALSE(fs::exists(target));
  EXPECT_FALSE(fs::exists(root / "no-such-folder" / "report.html.partial"));
  // A broken input: no page at all, not a partial one.
  const fs::path dir = copy_of(sine_run, "broken");
  fs::remove(dir / "trajectory.csv");
  EXPECT_THROW(lockworm::report::write_report(dir, dir / "report.html"), ReportError);
  EXPECT_FALSE(fs::exists(dir / "report.html"));
  EXPECT_FALSE(fs::exists(dir / "report.html.partial"));
}

TEST(Base64, Rfc4648TestVectors) {
  auto encode = [](const std::string& s) {
    const std::vector<std::uint8_t> bytes(s.begin(), s.end());
    return lockworm::report::base64_encode(bytes);
  };
  EXPECT_EQ(encode(""), "");
  EXPECT_EQ(encode("f"), "Zg==");
  EXPECT_EQ(encode("fo"), "Zm8=");
  EXPECT_EQ(encode("foo"), "Zm9v");
  EXPECT_EQ(encode("foob"), "Zm9vYg==");
  EXPECT_EQ(encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(encode("foobar"), "Zm9vYmFy");
  const std::vector<std::uint8_t> high = {0xfb, 0xff, 0xbf};
  EXPECT_EQ(lockworm::report::base64_encode(high), "+/+/");
}

TEST(Quantise, EndsAndMiddleOfTheRange) {
  std::vector<std::uint8_t> out;
  lockworm::report::append_quantised(out, -2.0, -2.0, 6.0);
  lockworm::report::append_quantised(out, 6.0, -2.0, 6.0);
  lockworm::report::append_quantised(out, 2.0, -2.0, 6.0);
  lockworm::report::append_quantised(out, 5.0, 5.0, 5.0);  // an empty range decodes to lo
  // Little-endian 0, 65535, 32768 = round(65535 / 2), and 0.
  EXPECT_EQ(out, (std::vector<std::uint8_t>{0x00, 0x00, 0xff, 0xff, 0x00, 0x80, 0x00, 0x00}));
}

TEST(NeuronClass, NamesFromTheConnectomeAndTheMotorCircuit) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"AVAL", "AVA"}, {"AVAR", "AVA"}, {"AVL", "AVL"},     {"AVM", "AVM"},   {"RMDDL", "RMD"}, {"RMDL", "RMD"},
      {"RMED", "RME"}, {"RMEV", "RME"}, {"IL1VR", "IL1"},   {"IL1L", "IL1"},  {"CEPDL", "CEP"}, {"SABD", "SAB"},
      {"DA1", "DA"},   {"DA01", "DA"},  {"VB11", "VB"},     {"AS10", "AS"},   {"VC4", "VC"},    {"I1L", "I1"},
      {"M2R", "M2"},   {"MCL", "MC"},   {"M4", "M4"},       {"I3", "I3"},     {"DB_u3", "DB"},  {"AVB", "AVB"},
      {"DVA", "DVA"},  {"PVR", "PVR"},  {"RID", "RID"},     {"OLLL", "OLL"},  {"URYDL", "URY"}, {"ALA", "ALA"},
  };
  for (const auto& [name, cls] : cases) EXPECT_EQ(lockworm::anatomy::neuron_class(name), cls) << name;
}

}  // namespace
