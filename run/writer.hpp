// The run's outputs as tables it appends rows to while it runs, each written
// to its file in the staging folder as the rows come (DESIGN.md, "Outputs"):
// memory stays flat however long the run, and a checkpoint keeps only where
// each table stands. One interface, whatever the format: CSV (the tables
// users read), raw float64 records (what the run reads back itself), or
// datasets of one HDF5 file (run/hdf5.hpp; run.format "hdf5").
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace lockworm::run {

// A staged output that is missing or does not match its checkpoint; the
// message names the file.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// How far a table has got: rows appended (header excluded) and the bytes of
// its file. A checkpoint keeps it; resume continues from it.
struct WriterPosition {
  std::uint64_t rows = 0;
  std::uint64_t bytes = 0;
};

// One field of a row: empty, a number, an integer or a text.
using Cell = std::variant<std::monostate, double, std::int64_t, std::string_view>;

// A column of a table: its name (the CSV header's), its unit and what its
// cells hold. CSV and f64 tables use the names only; an HDF5 table stores
// all three (run/hdf5.hpp).
enum class ColumnType { real, integer, text };
struct Column {
  std::string name;
  std::string unit;  // "" when dimensionless, or a text column
  ColumnType type = ColumnType::real;
};
std::vector<std::string> column_names(const std::vector<Column>& columns);

class TableWriter {
 public:
  virtual ~TableWriter() = default;
  // One row, a cell per column.
  virtual void append(std::span<const Cell> row) = 0;
  // A row of numbers: the first column, then the rest (the large tables).
  virtual void append(double first, std::span<const double> rest) = 0;
  // Pushes every row so far into the file and says where the table stands.
  virtual WriterPosition flush() = 0;
  virtual const std::filesystem::path& file() const = 0;
};

enum class TableFormat {
  csv,  // header line of column names; numbers with 9 significant digits; texts quoted (RFC 4180) when they must be
  f64,  // no header; one record of columns.size() native float64 per row (exact)
};

// Creates FILE (replacing one there) with the columns' header.
std::unique_ptr<TableWriter> create_table(TableFormat format, const std::filesystem::path& file,
                                          const std::vector<std::string>& columns);

// Continues FILE from `at` (a checkpoint's position of it): cuts what was
// written after it and appends from there. OutputError naming FILE when it
// is missing or shorter than `at`. check_table() is that check alone, so a
// caller can check every table before it changes any.
std::unique_ptr<TableWriter> reopen_table(TableFormat format, const std::filesystem::path& file,
                                          const std::vector<std::string>& columns, WriterPosition at);
void check_table(const std::filesystem::path& file, WriterPosition at);

// Reads an f64 table of `columns` values per row, one row at a time, until
// `row` returns false or the file ends.
void read_f64_rows(const std::filesystem::path& file, std::size_t columns,
                   const std::function<bool(std::span<const double>)>& row);

}  // namespace lockworm::run
