// What every fuzz target shares: the input written to a file, because each
// parser under test reads files as users give them (the error names the
// file), and the rule for what counts as a finding.
//
// A parser passes an input when it returns or throws its documented error
// (SceneError, ConnectomeError, CheckpointError: a message naming the file).
// Anything else escaping it, any sanitizer report, any hang, is a finding:
// the target lets it through and libFuzzer stops with the input saved.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace lockworm::fuzz {

// A scratch folder of this process, removed at exit.
inline const std::filesystem::path& scratch() {
  static const struct Dir {
    std::filesystem::path path;
    Dir() : path(std::filesystem::temp_directory_path() / ("lockworm-fuzz-" + std::to_string(::getpid()))) {
      std::filesystem::create_directories(path);
    }
    ~Dir() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  } dir;
  return dir.path;
}

// Writes the bytes to scratch()/name and returns the path.
inline std::filesystem::path write_input(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path file = scratch() / name;
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return file;
}

}  // namespace lockworm::fuzz
