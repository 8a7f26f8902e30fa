// Tables as HDF5 datasets: one file, one extendible, chunked and
// deflate-compressed dataset per table, appended to row by row through the
// TableWriter interface (run/writer.hpp) and read back a block of rows at a
// time, so neither side holds a whole table. A run writes its tables here
// when the scene says run.format "hdf5"; anything else with a table of rows
// (a sweep's summary) can write one the same way:
//
//   Hdf5File file = Hdf5File::create("sweep.h5");
//   auto table = file.create_table("summary", {{"time_s", "s"}, {"speed_mm_per_s", "mm/s"}});
//   table->append(0.0, values);
//   table->flush();
//   table.reset();
//   file.close();
//
// A table of numbers only is a 2-D float64 dataset (rows x columns); one with
// an integer or a text column is a 1-D dataset of a compound type, a member
// per column (integers int64, texts variable-length UTF-8, numbers float64
// with NaN for an empty cell). Each dataset carries the string-array
// attributes "columns" and "units" (one per column; "" where there is none).
// The file is written deterministically: no object timestamps, so the same
// rows give the same bytes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "run/writer.hpp"

namespace lockworm::run {

// An open HDF5 file. Errors are OutputError naming the file (and the
// dataset) with what HDF5 said.
class Hdf5File {
 public:
  // Creates FILE, replacing one there.
  static Hdf5File create(const std::filesystem::path& file);
  // Opens FILE to read.
  static Hdf5File open(const std::filesystem::path& file);
  Hdf5File(Hdf5File&&) noexcept;
  Hdf5File& operator=(Hdf5File&&) noexcept;
  ~Hdf5File();

  const std::filesystem::path& path() const;
  // A text attribute of the root group (e.g. the resolved scene).
  void set_attribute(const std::string& name, const std::string& text);
  std::string attribute(const std::string& name) const;
  bool has_dataset(const std::string& name) const;
  // A new table; its rows go into the file as they are appended (a chunk
  // of rows at a time) and at flush(). The writer keeps the file open: it
  // may outlive this object.
  std::unique_ptr<TableWriter> create_table(const std::string& name, const std::vector<Column>& columns);
  // Writes what is buffered and closes the file, throwing on failure (the
  // destructor closes too, silently).
  void close();

  struct Shared;

 private:
  friend class Hdf5TableReader;
  explicit Hdf5File(std::shared_ptr<Shared> shared);
  std::shared_ptr<Shared> shared_;
};

// A table of a file opened with Hdf5File::open, read a block of rows at a
// time. OutputError naming "FILE:/NAME" when it is missing or not a table
// this file's writer writes.
class Hdf5TableReader {
 public:
  Hdf5TableReader(const Hdf5File& file, const std::string& name);
  ~Hdf5TableReader();
  Hdf5TableReader(const Hdf5TableReader&) = delete;
  Hdf5TableReader& operator=(const Hdf5TableReader&) = delete;

  // "FILE:/NAME", how errors name the table.
  const std::string& where() const;
  const std::vector<Column>& columns() const;
  std::uint64_t rows() const;
  // The next row of a table of numbers (its values in column order); false
  // at the end. OutputError on a compound table.
  bool next(std::vector<double>& values);
  // The next row of any table with every cell as text: numbers as the CSV
  // tables write them (9 significant digits), an empty cell as "".
  bool next_text(std::vector<std::string>& fields);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace lockworm::run
