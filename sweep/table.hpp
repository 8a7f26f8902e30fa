// The sweep's tables, written once every run is accounted for.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace lockworm::sweep {

// Columns and rows of typed cells: a JSON string, number, boolean or null
// (empty) each, so that a writer of a typed format keeps the types.
struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<nlohmann::json>> rows;
};

// The aggregated table of every run's summary, DIR/sweep.csv and its HDF5
// copy DIR/sweep.h5 (dataset /sweep), each written through a staging file
// renamed when complete. The one place the table's formats are written.
void write_sweep_table(const std::filesystem::path& dir, const Table& table);

// A table as CSV at FILE, written atomically: a number as the JSON text of
// its value (exactly as summary.json holds it), a string as it is (quoted
// when it must be), null as an empty cell.
void write_csv_table(const std::filesystem::path& file, const Table& table);

// The same table as dataset NAME of a new HDF5 file FILE (run/hdf5.hpp),
// written atomically: a column of integers is int64, one holding any
// string is text (other cells as their JSON text), any other float64 with
// NaN for an empty cell.
void write_hdf5_table(const std::filesystem::path& file, const std::string& name, const Table& table);

}  // namespace lockworm::sweep
