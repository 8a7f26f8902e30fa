// Checkpoint and resume: a run stopped after a checkpoint and resumed from
// it must end with the same bytes, in every output file, as the run that was
// never stopped; the reference is that uninterrupted run.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "neural/circuits.hpp"
#include "run/checkpoint.hpp"
#include "run/run.hpp"
#include "scene/network_file.hpp"
#include "scene/scene.hpp"

namespace lockworm::run {

using namespace lockworm::scene;
using namespace lockworm::stimuli;
using namespace lockworm::analysis;

namespace {

namespace fs = std::filesystem;

struct Stop {};  // thrown from on_checkpoint: the run dies there

std::string bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

fs::path temp(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("lockworm-checkpoint-" + name);
  fs::remove_all(p);
  fs::remove(checkpoint_path(p));
  fs::remove_all(checkpoint_outputs_path(p));
  fs::remove_all(p.string() + ".partial");
  return p;
}

std::size_t lines(const std::string& text) { return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')); }

// A short touch experiment: engine, loop, touch state and stimuli log all
// carry across the checkpoint (the touch starts before it and ends after),
// and so do ASE's adapted level and the seeded noise.
Scene touch_scene(const std::string& backend) {
  return parse_scene(nlohmann::json::parse(R"({
    "worm": {"rings": 13, "lying_on": "left"},
    "driver": {"type": "neural", "circuit": "motor-circuit", "backend": ")" + backend + R"("},
    "stimuli": [{"type": "touch", "time_s": 0.05, "duration_s": 0.1, "position": 0.05, "force_uN": 2.0},
                {"type": "chemical", "at_mm": [1.0, 0.5], "sigma_mm": 0.5}],
    "neurons": {"noise_mV": 2.0},
    "run": {"duration_s": 0.2, "trajectory_every": 5, "seed": 7}})"),
                     "touch.json");
}

Scene sine_scene(const std::string& integrator) {
  return parse_scene(nlohmann::json::parse(R"({
    "worm": {"rings": 13},
    "solver": {"integrator": ")" + integrator + R"("},
    "run": {"duration_s": 0.12, "trajectory_every": 5}})"),
                     "sine.json");
}

void expect_same_outputs(const fs::path& a, const fs::path& b) {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(a)) {
    const fs::path other = b / entry.path().filename();
    ASSERT_TRUE(fs::exists(other)) << other;
    EXPECT_EQ(bytes(entry.path()), bytes(other)) << entry.path().filename();
    ++files;
  }
  EXPECT_EQ(files, std::distance(fs::directory_iterator(b), fs::directory_iterator()));
}

// Runs `scene` into `out` with a checkpoint every 0.04 s and kills it at the
// second one, leaving the checkpoint and its staging folder.
void stop_at_second_checkpoint(const Scene& scene, const fs::path& out) {
  RunOptions options;
  options.checkpoint_every = 0.04;
  int written = 0;
  options.on_checkpoint = [&](const fs::path& file) {
    EXPECT_EQ(file, checkpoint_path(out));
    EXPECT_FALSE(fs::exists(file.string() + ".partial"));
    if (++written == 2) throw Stop{};
  };
  EXPECT_THROW(run_scene(scene, out, options), Stop);
  EXPECT_FALSE(fs::exists(out)) << "a stopped run must leave no output folder";
  ASSERT_TRUE(fs::exists(checkpoint_path(out)));
}

// Runs `scene` into `out` with a checkpoint every 0.04 s and kills it after
// its last step, where the command line writes the report into the staging
// folder (and where a full disk would stop it).
void stop_while_writing_outputs(const Scene& scene, const fs::path& out) {
  RunOptions options;
  options.checkpoint_every = 0.04;
  options.before_commit = [](const fs::path&) { throw Stop{}; };
  EXPECT_THROW(run_scene(scene, out, options), Stop);
  EXPECT_FALSE(fs::exists(out)) << "a run that died must leave no output folder";
  ASSERT_TRUE(fs::exists(checkpoint_path(out)));
}

// Runs `scene` once straight through and once stopped (by default at its
// second checkpoint) and resumed, and compares every output.
void check_resume(const Scene& scene, const std::string& name,
                  void (*stop)(const Scene&, const fs::path&) = stop_at_second_checkpoint) {
  const fs::path straight = temp(name + "-straight");
  const fs::path stopped = temp(name + "-stopped");
  run_scene(scene, straight);

  stop(scene, stopped);

  RunOptions resume;
  resume_run(checkpoint_path(stopped), stopped, resume);
  expect_same_outputs(straight, stopped);
  EXPECT_FALSE(fs::exists(checkpoint_path(stopped))) << "a completed run removes its checkpoint";
  fs::remove_all(straight);
  fs::remove_all(stopped);
}

TEST(Checkpoint, ResumedNeuralRunIsByteIdenticalOnHls) { check_resume(touch_scene("hls"), "hls"); }
// The engine's state goes out and back in through the host port, as on the FPGA.
TEST(Checkpoint, ResumedNeuralRunIsByteIdenticalOnRtl) { check_resume(touch_scene("rtl"), "rtl"); }
TEST(Checkpoint, ResumedNeuralRunIsByteIdenticalOnFloat) { check_resume(touch_scene("float"), "float"); }
// CG starts from the previous step's solution: that guess is state too.
TEST(Checkpoint, ResumedSineRunIsByteIdenticalWithCg) { check_resume(sine_scene("implicit-euler-cg"), "cg"); }
TEST(Checkpoint, ResumedSineRunIsByteIdenticalWithCholmod) {
  check_resume(sine_scene("implicit-euler-cholmod"), "cholmod");
}

// Two neural steps per physics step: a checkpoint between them holds the
// theta of the first interval, which the physics step still needs.
TEST(Checkpoint, ResumedRunWithTwoNeuralStepsPerPhysicsStepIsByteIdentical) {
  Scene scene = touch_scene("hls");
  scene = parse_scene(
      [&] {
        nlohmann::json j = scene.resolved;
        j["solver"]["dt_s"] = 0.002;
        j["driver"]["neural_dt_s"] = 0.001;
        return j;
      }(),
      "touch-two-neural-steps.json");
  const fs::path straight = temp("two-neural-straight");
  const fs::path stopped = temp("two-neural-stopped");
  run_scene(scene, straight);

  RunOptions options;
  options.checkpoint_every = 0.041;  // 41 neural steps: half-way through a physics step
  options.on_checkpoint = [&](const fs::path&) { throw Stop{}; };
  EXPECT_THROW(run_scene(scene, stopped, options), Stop);
  ASSERT_TRUE(fs::exists(checkpoint_path(stopped)));
  const nlohmann::json saved = nlohmann::json::from_cbor(bytes(checkpoint_path(stopped)));
  EXPECT_EQ(saved["tick"], 41);
  EXPECT_TRUE(saved["loop"].contains("interval_theta")) << "the checkpoint must hold the first interval's theta";

  RunOptions resume;
  resume_run(checkpoint_path(stopped), stopped, resume);
  expect_same_outputs(straight, stopped);
  fs::remove_all(straight);
  fs::remove_all(stopped);
}

// Obstacles: warm starts are keyed by (node, surface), so the surfaces of
// the last step's contacts are state as well. Two walls 40 um either side of
// the straight body (28 um half-width) are touched as soon as it bends.
TEST(Checkpoint, ResumedRunBetweenWallsIsByteIdentical) {
  const Scene scene = parse_scene(nlohmann::json::parse(R"({
    "worm": {"rings": 13, "lying_on": "left"},
    "driver": {"type": "neural", "circuit": "motor-circuit", "backend": "hls"},
    "obstacles": [{"type": "wall", "x_mm": 0, "y_mm": -0.04, "normal": [0, 1], "mu": 0.2},
                  {"type": "wall", "x_mm": 0, "y_mm": 0.04, "normal": [0, -1], "mu": 0.2}],
    "run": {"duration_s": 0.2, "trajectory_every": 5}})"),
                                  "walls.json");
  // The stop at the second checkpoint must hold wall contacts.
  const fs::path probe = temp("walls-probe");
  stop_at_second_checkpoint(scene, probe);
  const nlohmann::json saved = nlohmann::json::from_cbor(bytes(checkpoint_path(probe)));
  const auto surfaces = saved["state"]["contact_surfaces"].get<std::vector<int>>();
  EXPECT_TRUE(std::any_of(surfaces.begin(), surfaces.end(), [](int s) { return s >= 0; }))
      << "no wall contact at the checkpoint: the test would not test the surfaces";
  fs::remove(checkpoint_path(probe));
  check_resume(scene, "walls");
}

// A run that dies after its last step, while it writes its outputs (where
// the command line writes the report, or where a full disk stops it), keeps
// a checkpoint that still resumes to the same bytes: the end of a run reads
// the staging folder the checkpoint needs and must not take anything from
// it before the folder is committed (it removed the recorded midlines, and
// the resume failed: "missing from the checkpoint's staging folder").
TEST(Checkpoint, RunThatDiesWritingItsOutputsResumesFromItsCheckpoint) {
  check_resume(touch_scene("hls"), "end", stop_while_writing_outputs);
}

// The checkpoint keeps the circuit itself: a network file changed or gone
// after the checkpoint does not change the resumed run. The file holds the
// motor circuit, and is replaced by the circuit without its A-type neurons
// (a different engine image) before the resume.
TEST(Checkpoint, ResumeRunsTheCheckpointedNetworkNotTheFileAsItIsNow) {
  const fs::path network = fs::path(::testing::TempDir()) / "lockworm-checkpoint-network.json";
  const auto write = [&](const neural::Circuit& c) {
    std::ofstream out(network);
    write_network(c, "checkpoint test", out);
  };
  write(neural::motor_circuit());
  nlohmann::json j = nlohmann::json::parse(R"({
    "worm": {"rings": 13, "lying_on": "left"},
    "driver": {"type": "neural", "backend": "hls"},
    "stimuli": [{"type": "touch", "time_s": 0.05, "duration_s": 0.1, "position": 0.05, "force_uN": 2.0}],
    "run": {"duration_s": 0.2, "trajectory_every": 5}})");
  j["driver"]["network"] = network.string();
  const Scene scene = parse_scene(j, "network.json");
  const fs::path straight = temp("network-straight");
  const fs::path stopped = temp("network-stopped");
  run_scene(scene, straight);
  stop_at_second_checkpoint(scene, stopped);

  neural::Circuit other = neural::motor_circuit();
  neural::ablate(other, {"DA", "VA"});
  write(other);
  resume_run(checkpoint_path(stopped), stopped, RunOptions{});
  expect_same_outputs(straight, stopped);
  // The changed file is what a new run reads: its outputs differ.
  const fs::path fresh = temp("network-fresh");
  run_scene(parse_scene(j, "network.json"), fresh);
  EXPECT_NE(bytes(straight / "neurons.csv"), bytes(fresh / "neurons.csv"));
  for (const fs::path& p : {straight, stopped, fresh}) fs::remove_all(p);
  fs::remove(network);
}

// The connectome's circuit goes through the checkpoint as a network file
// too (its senses, commands and proprioceptors in the file's order).
TEST(Checkpoint, ResumedConnectomeRunIsByteIdentical) {
  if (!fs::exists(fs::path(LOCKWORM_CONNECTOME_DIR) / "neurons.csv"))
    GTEST_SKIP() << "connectome tables not found in " << LOCKWORM_CONNECTOME_DIR << " (set LOCKWORM_CONNECTOME_DIR)";
  const Scene scene = parse_scene(nlohmann::json::parse(R"({
    "worm": {"rings": 13, "lying_on": "left"},
    "driver": {"type": "neural", "circuit": "connectome", "backend": "hls"},
    "stimuli": [{"type": "touch", "time_s": 0.05, "duration_s": 0.1, "position": 0.05, "force_uN": 2.0},
                {"type": "chemical", "at_mm": [1.0, 0.5], "sigma_mm": 0.5}],
    "run": {"duration_s": 0.2, "trajectory_every": 5}})"),
                                  "connectome.json");
  check_resume(scene, "connectome");
}

// Checkpointing itself must not change the run; its outputs are staged as
// it goes.
TEST(Checkpoint, CheckpointedRunMatchesThePlainRun) {
  const Scene scene = touch_scene("hls");
  const fs::path plain = temp("plain");
  const fs::path checked = temp("checked");
  run_scene(scene, plain);
  RunOptions options;
  options.checkpoint_every = 0.01;
  int written = 0;
  std::size_t previous = 0;
  options.on_checkpoint = [&](const fs::path&) {
    ++written;
    // Each checkpoint finds the rows so far in the staging folder, the
    // beginning of what the plain run wrote: 1 ms neural steps, a frame
    // every 5, so 2 frames and 10 neuron rows per checkpoint.
    const fs::path staging = checkpoint_outputs_path(checked);
    const std::string trajectory = bytes(staging / "trajectory.csv");
    const std::string neurons = bytes(staging / "neurons.csv");
    EXPECT_EQ(lines(trajectory), 2u + 2u * static_cast<std::size_t>(written));
    EXPECT_EQ(lines(neurons), 1u + 10u * static_cast<std::size_t>(written));
    EXPECT_EQ(trajectory, bytes(plain / "trajectory.csv").substr(0, trajectory.size()));
    EXPECT_EQ(neurons, bytes(plain / "neurons.csv").substr(0, neurons.size()));
    EXPECT_GT(trajectory.size(), previous);
    previous = trajectory.size();
  };
  run_scene(scene, checked, options);
  EXPECT_EQ(written, 19);  // at 0.01 .. 0.19 s; none at the end
  expect_same_outputs(plain, checked);
  EXPECT_FALSE(fs::exists(checkpoint_outputs_path(checked)));
  fs::remove_all(plain);
  fs::remove_all(checked);
}

class BadCheckpoint : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test: ctest runs them in parallel.
    out_ = temp(std::string("bad-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    RunOptions options;
    options.checkpoint_every = 0.04;
    options.on_checkpoint = [](const fs::path&) { throw Stop{}; };
    EXPECT_THROW(run_scene(touch_scene("hls"), out_, options), Stop);
    good_ = nlohmann::json::from_cbor(bytes(checkpoint_path(out_)));
  }
  void TearDown() override {
    fs::remove(checkpoint_path(out_));
    fs::remove_all(checkpoint_outputs_path(out_));
    fs::remove_all(out_);
  }
  void write(const nlohmann::json& j) {
    const auto cbor = nlohmann::json::to_cbor(j);
    std::ofstream(checkpoint_path(out_), std::ios::binary)
        .write(reinterpret_cast<const char*>(cbor.data()), static_cast<std::streamsize>(cbor.size()));
  }
  void expect_error(const std::string& text) {
    try {
      resume_run(checkpoint_path(out_), out_);
      FAIL() << "resumed a bad checkpoint";
    } catch (const CheckpointError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(checkpoint_path(out_).string()), std::string::npos) << what;
      EXPECT_NE(what.find(text), std::string::npos) << what;
    }
    EXPECT_FALSE(fs::exists(out_));
  }
  fs::path out_;
  nlohmann::json good_;
};

TEST_F(BadCheckpoint, GarbageIsNotACheckpoint) {
  std::ofstream(checkpoint_path(out_)) << "not cbor";
  expect_error("not a lockworm checkpoint");
}

TEST_F(BadCheckpoint, TruncatedFileIsRejected) {
  const std::string all = bytes(checkpoint_path(out_));
  std::ofstream(checkpoint_path(out_), std::ios::binary) << all.substr(0, all.size() / 2);
  expect_error("not a lockworm checkpoint");
}

TEST_F(BadCheckpoint, AnImpossibleCborLengthIsNotACheckpoint) {
  // Found by tests/fuzz/fuzz_checkpoint: a map of 8e18 entries once escaped
  // as the JSON library's own exception, naming no file. The bytes: a CBOR
  // map with a 64-bit length and nothing after it.
  const unsigned char cbor[] = {0xbb, 0x72, 0x63, 0x6b, 0x70, 0x6f, 0x69, 0x6e, 0x74};
  std::ofstream(checkpoint_path(out_), std::ios::binary).write(reinterpret_cast<const char*>(cbor), sizeof cbor);
  expect_error("not a lockworm checkpoint");
}

TEST_F(BadCheckpoint, AVersionThatIsNoNumberIsRejected) {
  good_["version"] = "3";
  write(good_);
  expect_error("version \"3\" is not a whole number");
}

TEST_F(BadCheckpoint, OtherVersionIsRejected) {
  good_["version"] = 99;
  write(good_);
  expect_error("version 99");
}

TEST_F(BadCheckpoint, BodyOfAnotherSizeIsRejected) {
  auto x = good_["state"]["x"].get<std::vector<double>>();
  x.resize(x.size() - 3);
  good_["state"]["x"] = x;
  write(good_);
  expect_error("nodes");
}

TEST_F(BadCheckpoint, EngineOfAnotherSizeIsRejected) {
  auto words = good_["engine"]["integers"].get<std::vector<std::int64_t>>();
  words.pop_back();
  good_["engine"]["integers"] = words;
  write(good_);
  expect_error("engine");
}

TEST_F(BadCheckpoint, MissingPartIsRejected) {
  good_.erase("loop");
  write(good_);
  expect_error("damaged checkpoint");
}

// Version 2 checkpoints held the outputs themselves; their runs cannot go on
// in a staging folder they never had.
TEST_F(BadCheckpoint, OlderVersionIsRejected) {
  good_["version"] = 2;
  write(good_);
  expect_error("version 2 is not supported");
}

// The checkpoint holds where each output stood; the outputs are in the
// staging folder beside it, and resume refuses one that lost any of them.
TEST_F(BadCheckpoint, ShorterStagingFileIsRejected) {
  const fs::path trajectory = checkpoint_outputs_path(out_) / "trajectory.csv";
  const fs::path muscles = checkpoint_outputs_path(out_) / "muscles.csv";
  const std::string kept = bytes(muscles);
  fs::resize_file(trajectory, fs::file_size(trajectory) / 2);
  expect_error(trajectory.string());
  EXPECT_EQ(bytes(muscles), kept) << "a refused resume must leave the staging folder as it was";
}

TEST_F(BadCheckpoint, MissingStagingFileIsRejected) {
  const fs::path neurons = checkpoint_outputs_path(out_) / "neurons.csv";
  fs::remove(neurons);
  expect_error(neurons.string());
}

TEST_F(BadCheckpoint, MissingStagingFolderIsRejected) {
  fs::remove_all(checkpoint_outputs_path(out_));
  expect_error((checkpoint_outputs_path(out_) / "trajectory.csv").string());
}

// The outputs reach their files while the run goes, not at its end: by the
// last frame most of the trajectory is in the staging file (the writer's
// buffer holds at most 64 KiB), and it is the beginning of the final file.
TEST(Checkpoint, OutputsAreWrittenAsTheRunGoes) {
  const fs::path out = temp("streamed");
  std::string staged;
  RunOptions options;
  options.on_frame = [&](double) { staged = bytes(out.string() + ".partial/trajectory.csv"); };
  run_scene(touch_scene("hls"), out, options);
  const std::string final_bytes = bytes(out / "trajectory.csv");
  EXPECT_FALSE(staged.empty());
  EXPECT_GE(staged.size() + (64u << 10), final_bytes.size());
  EXPECT_EQ(staged, final_bytes.substr(0, staged.size()));
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
  fs::remove_all(out);
}

TEST(Checkpoint, IntervalShorterThanAStepIsAnError) {
  RunOptions options;
  options.checkpoint_every = 1e-4;  // the neural step is 1 ms
  try {
    run_scene(touch_scene("hls"), temp("short"), options);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("--checkpoint-every"), std::string::npos) << e.what();
  }
}

TEST(Checkpoint, PathIsBesideTheOutputFolder) {
  EXPECT_EQ(checkpoint_path("runs/a"), fs::path("runs/a.checkpoint"));
  EXPECT_EQ(checkpoint_path("runs/a/"), fs::path("runs/a.checkpoint"));
}

}  // namespace
}  // namespace lockworm::run
