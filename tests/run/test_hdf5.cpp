// run.format "hdf5": the same scene run once with CSV tables and once with
// run.h5, every dataset of run.h5 against the CSV of the other run (read by
// the project's RFC 4180 reader; CSV keeps 9 significant digits, so values
// agree to that precision), its attributes, the same bytes from two runs,
// and the errors. tests/run/h5py_check.py reads the file with h5py too.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "neural/csv.hpp"
#include "run/checkpoint.hpp"
#include "run/hdf5.hpp"
#include "run/run.hpp"
#include "scene/scene.hpp"

namespace lockworm::run {
namespace {

namespace fs = std::filesystem;

// Per process: ctest runs each test of a suite in a process of its own,
// two at a time, and every Hdf5Run process makes the suite's runs.
fs::path temp(const std::string& name) {
  const fs::path p =
      fs::path(::testing::TempDir()) / ("lockworm-hdf5-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::remove_all(p.string() + ".partial");
  return p;
}

std::string bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A short closed-loop run with every table: a touch (position and force, no
// place) and a chemical field (a place, no position) fill the stimuli table's
// empty cells both ways.
scene::Scene neural_scene(const std::string& format) {
  return scene::parse_scene(nlohmann::json::parse(R"({
    "worm": {"rings": 13, "lying_on": "left"},
    "driver": {"type": "neural", "circuit": "motor-circuit", "backend": "hls"},
    "stimuli": [{"type": "touch", "time_s": 0.05, "duration_s": 0.1, "position": 0.05, "force_uN": 2.0},
                {"type": "chemical", "at_mm": [1.0, 0.5], "sigma_mm": 0.5}],
    "run": {"duration_s": 0.2, "trajectory_every": 5, "format": ")" + format + R"("}})"),
                            "hdf5-test.json");
}

// The runs the tests compare, made once.
class Hdf5Run : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    csv_ = new fs::path(temp("csv"));
    h5_ = new fs::path(temp("h5"));
    run_scene(neural_scene("csv"), *csv_);
    run_scene(neural_scene("hdf5"), *h5_);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*csv_);
    fs::remove_all(*h5_);
    delete csv_;
    delete h5_;
  }
  static fs::path* csv_;
  static fs::path* h5_;
};
fs::path* Hdf5Run::csv_ = nullptr;
fs::path* Hdf5Run::h5_ = nullptr;

TEST_F(Hdf5Run, WritesOneFileInsteadOfTheTables) {
  for (const char* table : {"trajectory.csv", "neurons.csv", "muscles.csv", "stimuli.csv"}) {
    EXPECT_TRUE(fs::exists(*csv_ / table)) << table;
    EXPECT_FALSE(fs::exists(*h5_ / table)) << table;
  }
  for (const char* kept : {"run.h5", "summary.json", "scene.resolved.json", "trajectory.wcon"})
    EXPECT_TRUE(fs::exists(*h5_ / kept)) << kept;
  EXPECT_FALSE(fs::exists(*h5_ / ".midlines.f64"));
  const auto summary = nlohmann::json::parse(bytes(*h5_ / "summary.json"));
  EXPECT_EQ(summary["format"], "hdf5");
  EXPECT_EQ(summary["neurons"]["file"], "run.h5");
  EXPECT_EQ(summary["neurons"]["dataset"], "/neurons");
  // What the run measured does not depend on how its tables are stored.
  const auto csv_summary = nlohmann::json::parse(bytes(*csv_ / "summary.json"));
  for (const char* key : {"distance_mm", "speed_mm_per_s", "steps", "neural_steps", "saturations"})
    EXPECT_EQ(summary[key], csv_summary[key]) << key;
  EXPECT_EQ(bytes(*h5_ / "trajectory.wcon"), bytes(*csv_ / "trajectory.wcon"));
  EXPECT_EQ(bytes(*h5_ / "scene.resolved.json").find("\"format\": \"hdf5\"") != std::string::npos, true);
}

// Every dataset has the CSV table's columns, rows and values.
TEST_F(Hdf5Run, EveryDatasetHoldsTheCsvValues) {
  const Hdf5File file = Hdf5File::open(*h5_ / "run.h5");
  for (const std::string table : {"trajectory", "neurons", "muscles", "stimuli"}) {
    SCOPED_TRACE(table);
    const neural::CsvTable csv = neural::read_csv(*csv_ / (table + ".csv"));
    Hdf5TableReader h5(file, table);
    ASSERT_EQ(column_names(h5.columns()), csv.header);
    ASSERT_EQ(h5.rows(), csv.records.size());
    ASSERT_GT(h5.rows(), 1u);
    std::vector<double> values;
    std::vector<std::string> fields;
    for (const neural::CsvRecord& record : csv.records) {
      if (table != "stimuli") {
        ASSERT_TRUE(h5.next(values));
        for (std::size_t c = 0; c < values.size(); ++c) {
          const double expected = std::stod(record.fields[c]);
          // 9 significant digits: within half a unit of the 9th.
          ASSERT_NEAR(values[c], expected, 5e-9 * std::abs(expected) + 1e-300)
              << csv.where(record) << csv.header[c];
        }
      } else {
        ASSERT_TRUE(h5.next_text(fields));
        ASSERT_EQ(fields, record.fields) << csv.where(record);
      }
    }
    EXPECT_FALSE(h5.next_text(fields));
  }
}

TEST_F(Hdf5Run, ColumnsHaveUnitsAndTheFileHasTheScene) {
  const Hdf5File file = Hdf5File::open(*h5_ / "run.h5");
  const auto unit_of = [&](const std::string& table, const std::string& column) {
    Hdf5TableReader t(file, table);
    for (const Column& c : t.columns())
      if (c.name == column) return c.unit;
    ADD_FAILURE() << table << " has no column " << column;
    return std::string();
  };
  EXPECT_EQ(unit_of("trajectory", "time_s"), "s");
  EXPECT_EQ(unit_of("trajectory", "n0_y_m"), "m");
  Hdf5TableReader neurons(file, "neurons");
  ASSERT_GT(neurons.columns().size(), 1u);
  for (std::size_t c = 1; c < neurons.columns().size(); ++c) EXPECT_EQ(neurons.columns()[c].unit, "mV");
  EXPECT_EQ(unit_of("muscles", "MDL01"), "");
  EXPECT_EQ(unit_of("stimuli", "force_uN"), "uN");
  Hdf5TableReader stimuli(file, "stimuli");
  EXPECT_EQ(stimuli.columns()[2].type, ColumnType::text);
  EXPECT_EQ(stimuli.columns()[1].type, ColumnType::integer);
  EXPECT_EQ(nlohmann::json::parse(file.attribute("scene")), nlohmann::json::parse(bytes(*h5_ / "scene.resolved.json")));
}

// No timestamps: the same scene gives the same bytes of run.h5.
TEST_F(Hdf5Run, SameSceneGivesTheSameBytes) {
  const fs::path again = temp("h5-again");
  run_scene(neural_scene("hdf5"), again);
  EXPECT_EQ(bytes(again / "run.h5"), bytes(*h5_ / "run.h5"));
  fs::remove_all(again);
}

// Rows of many chunks (and a last chunk only partly full) come back in
// order; a table without text columns is one of numbers.
TEST(Hdf5Table, ManyChunksReadBackInOrder) {
  const fs::path dir = temp("chunks");
  fs::create_directories(dir);
  {
    Hdf5File file = Hdf5File::create(dir / "t.h5");
    auto table = file.create_table("t", {{"i", ""}, {"twice", "m"}});
    for (int i = 0; i < 40000; ++i) {
      const double rest[] = {2.0 * i};
      table->append(i, rest);
    }
    EXPECT_EQ(table->flush().rows, 40000u);
    table.reset();
    file.close();
  }
  const Hdf5File file = Hdf5File::open(dir / "t.h5");
  Hdf5TableReader t(file, "t");
  ASSERT_EQ(t.rows(), 40000u);
  std::vector<double> row;
  for (int i = 0; i < 40000; ++i) {
    ASSERT_TRUE(t.next(row));
    ASSERT_EQ(row[0], i);
    ASSERT_EQ(row[1], 2.0 * i);
  }
  EXPECT_FALSE(t.next(row));
  fs::remove_all(dir);
}

std::string scene_error(const std::string& run_section) {
  try {
    scene::parse_scene(nlohmann::json::parse(R"({"run": )" + run_section + "}"), "bad.json");
  } catch (const scene::SceneError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Hdf5Errors, UnknownFormatNamesTheKeyAndTheChoices) {
  EXPECT_EQ(scene_error(R"({"format": "netcdf"})"),
            "bad.json: run.format: 'netcdf' is not allowed; allowed: csv, hdf5");
  EXPECT_EQ(scene_error(R"({"format": 5})"), "bad.json: run.format: must be a string; allowed: csv, hdf5");
}

// Refused before the run starts: nothing is written.
TEST(Hdf5Errors, CheckpointsAreRefused) {
  const fs::path out = temp("checkpointed");
  RunOptions options;
  options.checkpoint_every = 0.05;
  try {
    run_scene(neural_scene("hdf5"), out, options);
    ADD_FAILURE() << "no error";
  } catch (const scene::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("--checkpoint-every: hdf5-test.json sets run.format \"hdf5\""),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(checkpoint_path(out)));
  EXPECT_FALSE(fs::exists(checkpoint_outputs_path(out)));
}

TEST(Hdf5Errors, FilesThatCannotBeWrittenOrReadAreNamed) {
  const fs::path dir = temp("errors");
  fs::create_directories(dir);
  const fs::path nowhere = dir / "missing-folder" / "x.h5";
  try {
    Hdf5File::create(nowhere);
    ADD_FAILURE() << "no error";
  } catch (const OutputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(nowhere.string() + ": cannot be created (", 0), 0u) << e.what();
  }
  std::ofstream(dir / "junk.h5") << "not hdf5\n";
  try {
    Hdf5File::open(dir / "junk.h5");
    ADD_FAILURE() << "no error";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("junk.h5: not an HDF5 file"), std::string::npos) << e.what();
  }
  {
    Hdf5File file = Hdf5File::create(dir / "t.h5");
    file.close();
  }
  const Hdf5File file = Hdf5File::open(dir / "t.h5");
  try {
    Hdf5TableReader t(file, "neurons");
    ADD_FAILURE() << "no error";
  } catch (const OutputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "t.h5").string() + ":/neurons: no such dataset");
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace lockworm::run
