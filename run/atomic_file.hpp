// Write-then-rename: a file or folder is built under a temporary name beside
// its final one and renamed when complete, so that a reader, or a program
// killed at any moment, sees either nothing (or the previous version) or the
// whole new one (DESIGN.md, "nothing half-written is left behind").
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string_view>

namespace lockworm::run {

// A write or rename that failed; the message names the file.
class FileWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// TARGET's temporary sibling (TARGET.partial unless named), which becomes
// TARGET on commit() and is removed (file or folder, with its contents) when
// the object goes away uncommitted, unless keep() was called. It creates
// nothing: the caller writes the partial path, or hands it to a writer.
class PendingPath {
 public:
  explicit PendingPath(std::filesystem::path target, std::filesystem::path partial = {});
  ~PendingPath();
  PendingPath(const PendingPath&) = delete;
  PendingPath& operator=(const PendingPath&) = delete;

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& partial() const { return partial_; }
  // Renames the partial path to the target, replacing what was there (a
  // folder target is removed first: rename cannot replace a non-empty one).
  void commit();
  // Leaves the partial path in place when this object goes away (a
  // checkpoint names it, and resume continues in it).
  void keep() { kept_ = true; }

 private:
  std::filesystem::path target_;
  std::filesystem::path partial_;
  bool done_ = false;
  bool kept_ = false;
};

// Writes `bytes` to FILE.partial and renames it to FILE.
void write_file_atomically(const std::filesystem::path& file, std::string_view bytes);

}  // namespace lockworm::run
