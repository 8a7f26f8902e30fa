// The connectome loader with one of its four tables replaced by arbitrary
// bytes (the first byte picks which), the others the published ones from
// LOCKWORM_CONNECTOME_DIR: the CSV reader and every check on names, counts,
// signs and muscle rows. Seeds: the published tables themselves.
#include <array>
#include <filesystem>

#include "neural/connectome.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace {

constexpr std::array<const char*, 4> kTables = {"neurons.csv", "varshney2011_neuron_neuron.csv",
                                                "c302_neuron_neuron.csv", "c302_neuron_muscle.csv"};

// scratch()/tables: links to the published tables, one replaced per input.
const std::filesystem::path& tables() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d = lockworm::fuzz::scratch() / "tables";
    std::filesystem::create_directories(d);
    for (const char* name : kTables)
      std::filesystem::create_symlink(std::filesystem::path(LOCKWORM_CONNECTOME_DIR) / name, d / name);
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const char* name = kTables[data[0] % kTables.size()];
  const std::filesystem::path file = tables() / name;
  std::filesystem::remove(file);
  {
    std::ofstream out(file, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  lockworm::neural::ConnectomeOptions options;
  options.dir = tables();
  try {
    (void)lockworm::neural::load_connectome(options);
  } catch (const lockworm::neural::ConnectomeError&) {
    // The documented answer to a bad table.
  }
  std::filesystem::remove(file);
  std::filesystem::create_symlink(std::filesystem::path(LOCKWORM_CONNECTOME_DIR) / name, file);
  return 0;
}
