// Writes host-port test vectors for the independent-simulator checks
// (tests/rtl/CMakeLists.txt), and what two models answer to them: the HLS
// kernel behind its C++ register map (the golden model) and the Verilator
// model of the RTL. tb_lw_engine.sv replays the same vectors under Icarus
// Verilog, on the RTL and on yosys's iCE40 netlist of it, and the check
// wants every output file identical byte for byte.
//
// Vector file (<case>.vec), one host-port transaction per line, hex without
// a prefix; a line starting with '#' is a comment:
//   W <addr> <data>   write: one cycle with req and we, 18-bit address, 32-bit data
//   R <addr>          read: one cycle with req; the answer is taken the next cycle
//   S                 step: write 1 to CTRL, then clock until busy falls
// Output files (<case>.hls.out, <case>.verilator.out, and the testbench's),
// one line per R and per S, nothing for W:
//   R <addr %05x> <data %08x>
//   S <busy cycles, decimal>
// The address is repeated so that a difference reads without the vectors.
//
// Usage: lw_make_vectors <rtl|gate> <output folder>
// Writes <case>.vec, <case>.hls.out, <case>.verilator.out for every case of
// the suite and cases.txt (the case names, one a line), each through a
// temporary file renamed into place.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <string_view>

#include "engine/rtl_host_port.hpp"
#include "hls/random_image.hpp"

namespace lockworm {
namespace {

namespace fs = std::filesystem;
using hls::address;

struct Case {
  const char* name;
  hls::RandomSpec spec;  // neurons, entries, muscles, muscle entries, extreme fraction
  int steps;
  uint64_t seed;
};

// Seeds differ from tests/engine/test_engine.cpp so that these vectors add
// networks rather than repeat them.
const Case kRtlCases[] = {
    {"one_neuron", {1, 5, 1, 2, 0.2}, 24, 301},
    {"small", {7, 40, 3, 9, 0.1}, 30, 302},
    {"saturating", {16, 300, 8, 40, 0.6}, 30, 303},
    {"sixty", {60, 480, 24, 120, 0.05}, 24, 304},
};

// Icarus simulates the zero-delay netlist at about a hundred cycles per
// second while a step runs (each flop update ripples through the carry
// chains), so one small network for 8 steps. With libstdc++ this seed gives
// every entry kind including the reserved one, a row end that points
// backwards, three bistable neurons, and V saturating at both limits.
const Case kGateCases[] = {
    {"gate_small", {5, 20, 2, 6, 0.25}, 8, 409},
};

// A file that appears under its name only when complete.
class OutFile {
 public:
  explicit OutFile(fs::path path) : path_(std::move(path)), tmp_(path_.string() + ".tmp") {
    out_.open(tmp_, std::ios::binary | std::ios::trunc);
    if (!out_) throw std::runtime_error("cannot write " + tmp_.string());
  }
  std::ostream& stream() { return out_; }
  void commit() {
    out_.close();
    if (!out_) throw std::runtime_error("error writing " + tmp_.string());
    fs::rename(tmp_, path_);
  }
  ~OutFile() {
    if (out_.is_open()) {
      out_.close();
      std::error_code ignored;
      fs::remove(tmp_, ignored);
    }
  }

 private:
  fs::path path_;
  fs::path tmp_;
  std::ofstream out_;
};

std::string format(const char* fmt, uint32_t a, uint32_t b = 0) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

// Sends every transaction to both models and logs it: the vector, and each
// model's answer in the output format.
class Recorder final : public hls::HostPort {
 public:
  Recorder(std::ostream& vec, std::ostream& hls_out, std::ostream& rtl_out)
      : vec_(vec), hls_out_(hls_out), rtl_out_(rtl_out) {}

  void write(uint32_t addr, uint32_t data) override {
    vec_ << format("W %05x %08x\n", addr, data);
    hls_.write(addr, data);
    rtl_.write(addr, data);
  }
  uint32_t read(uint32_t addr) override {
    vec_ << format("R %05x\n", addr);
    const uint32_t want = hls_.read(addr);
    hls_out_ << format("R %05x %08x\n", addr, want);
    rtl_out_ << format("R %05x %08x\n", addr, rtl_.read(addr));
    return want;
  }
  uint32_t step() override {
    vec_ << "S\n";
    const uint32_t want = hls_.step();
    hls_out_ << format("S %u\n", want);
    rtl_out_ << format("S %u\n", rtl_.step());
    return want;
  }

 private:
  std::ostream& vec_;
  std::ostream& hls_out_;
  std::ostream& rtl_out_;
  hls::HlsHostPort hls_;
  engine::RtlHostPort rtl_;
};

// The same traffic as tests/engine/test_engine.cpp (load, then per step new
// inputs, start, read every output), after a short probe of the identity,
// the capacities and the sticky access-error bit, which the netlist must
// also get right.
void record(const Case& c, std::ostream& vec, Recorder& port) {
  vec << "# lockworm host-port vectors, case " << c.name << ": neurons " << c.spec.neurons << ", entries "
      << c.spec.entries << ", muscles " << c.spec.muscles << ", muscle entries " << c.spec.muscle_entries
      << ", extreme fraction " << c.spec.extreme_fraction << ", steps " << c.steps << ", seed " << c.seed << "\n";
  for (uint32_t r : {hls::kRegId, hls::kRegMaxNeurons, hls::kRegMaxEntries, hls::kRegMaxMuscles, hls::kRegStatus})
    port.read(address(hls::kRegionReg, r));
  port.write(address(hls::kRegionTheta, hls::kMaxMuscles), 0x5u);
  port.read(address(hls::kRegionReg, hls::kRegStatus));
  port.read(address(hls::kRegionSigmoid, hls::kSigmoidSize));
  port.write(address(hls::kRegionReg, hls::kRegStatus), hls::kStatusAccessError);
  port.read(address(hls::kRegionReg, hls::kRegStatus));

  std::mt19937_64 rng(c.seed);
  auto config = std::make_unique<hls::EngineConfig>();
  auto state = std::make_unique<hls::EngineState>();
  hls::random_engine(rng, c.spec, *config, *state);
  vec << "# configuration\n";
  hls::load(port, *config, *state);
  for (int step = 0; step < c.steps; ++step) {
    vec << "# step " << step << "\n";
    for (const auto& [addr, data] : hls::random_inputs(rng, c.spec.neurons, c.spec.extreme_fraction))
      port.write(addr, data);
    port.step();
    hls::read_outputs(port, c.spec.neurons, c.spec.muscles);
  }
}

void write_case(const Case& c, const fs::path& dir) {
  OutFile vec(dir / (std::string(c.name) + ".vec"));
  OutFile hls_out(dir / (std::string(c.name) + ".hls.out"));
  OutFile rtl_out(dir / (std::string(c.name) + ".verilator.out"));
  {
    Recorder port(vec.stream(), hls_out.stream(), rtl_out.stream());
    record(c, vec.stream(), port);
  }
  vec.commit();
  hls_out.commit();
  rtl_out.commit();
}

int run(int argc, char** argv) {
  const std::string_view usage = "usage: lw_make_vectors <rtl|gate> <output folder>\n";
  if (argc != 3) {
    std::cerr << usage;
    return 2;
  }
  const std::string_view suite = argv[1];
  std::span<const Case> cases;
  if (suite == "rtl") cases = kRtlCases;
  else if (suite == "gate") cases = kGateCases;
  else {
    std::cerr << "lw_make_vectors: unknown suite '" << suite << "' (allowed: rtl, gate)\n" << usage;
    return 2;
  }
  const fs::path dir = argv[2];
  fs::create_directories(dir);
  OutFile list(dir / "cases.txt");
  for (const Case& c : cases) {
    write_case(c, dir);
    list.stream() << c.name << "\n";
  }
  list.commit();
  return 0;
}

}  // namespace
}  // namespace lockworm

int main(int argc, char** argv) {
  try {
    return lockworm::run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "lw_make_vectors: " << e.what() << "\n";
    return 1;
  }
}
