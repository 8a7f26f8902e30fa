#include "run/atomic_file.hpp"

#include <fstream>
#include <system_error>

namespace lockworm::run {

namespace fs = std::filesystem;

PendingPath::PendingPath(fs::path target, fs::path partial)
    : target_(std::move(target)), partial_(std::move(partial)) {
  if (partial_.empty()) partial_ = target_.string() + ".partial";
}

PendingPath::~PendingPath() {
  std::error_code ignored;
  if (!done_ && !kept_) fs::remove_all(partial_, ignored);
}

void PendingPath::commit() {
  std::error_code ec;
  if (fs::is_directory(target_) && fs::is_directory(partial_)) fs::remove_all(target_, ec);
  // For a file, rename() replaces the previous one in one step.
  if (!ec) fs::rename(partial_, target_, ec);
  if (ec) throw FileWriteError(target_.string() + ": cannot be written (" + ec.message() + ")");
  done_ = true;
}

void write_file_atomically(const fs::path& file, std::string_view bytes) {
  PendingPath pending(file);
  {
    std::ofstream out(pending.partial(), std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out)
      throw FileWriteError(pending.partial().string() + ": write failed (is the disk full, or a file-size limit reached?)");
  }
  pending.commit();
}

}  // namespace lockworm::run
