#include "sweep/table.hpp"

#include <cmath>
#include <limits>

#include "run/atomic_file.hpp"
#include "run/hdf5.hpp"
#include "run/writer.hpp"

namespace lockworm::sweep {

void write_csv_table(const std::filesystem::path& file, const Table& table) {
  run::PendingPath pending(file);
  {
    const auto csv = run::create_table(run::TableFormat::csv, pending.partial(), table.columns);
    std::vector<std::string> texts;
    std::vector<run::Cell> cells;
    for (const auto& row : table.rows) {
      texts.clear();
      for (const nlohmann::json& v : row) texts.push_back(v.is_null() ? "" : v.is_string() ? v.get<std::string>() : v.dump());
      cells.assign(texts.begin(), texts.end());
      csv->append(cells);
    }
    csv->flush();
  }
  pending.commit();
}

namespace {

// What a column of typed cells becomes in HDF5: integers when every cell is
// one (seeds, counts), text when any cell is a string (ids, status, errors,
// text overrides), numbers otherwise (an empty cell is NaN there).
run::ColumnType column_type(const Table& table, std::size_t c) {
  bool all_integers = true;
  for (const auto& row : table.rows) {
    const nlohmann::json& v = row[c];
    if (v.is_string() || v.is_array() || v.is_object()) return run::ColumnType::text;
    if (!(v.is_number_integer() || v.is_boolean())) all_integers = false;
  }
  return all_integers && !table.rows.empty() ? run::ColumnType::integer : run::ColumnType::real;
}

}  // namespace

void write_hdf5_table(const std::filesystem::path& file, const std::string& name, const Table& table) {
  std::vector<run::Column> columns;
  for (std::size_t c = 0; c < table.columns.size(); ++c) columns.push_back({table.columns[c], "", column_type(table, c)});
  run::PendingPath pending(file);
  {
    run::Hdf5File h5 = run::Hdf5File::create(pending.partial());
    const auto writer = h5.create_table(name, columns);
    std::vector<std::string> texts(columns.size());
    std::vector<run::Cell> cells(columns.size());
    for (const auto& row : table.rows) {
      for (std::size_t c = 0; c < columns.size(); ++c) {
        const nlohmann::json& v = row[c];
        switch (columns[c].type) {
          case run::ColumnType::text:
            texts[c] = v.is_null() ? "" : v.is_string() ? v.get<std::string>() : v.dump();
            cells[c] = std::string_view(texts[c]);
            break;
          case run::ColumnType::integer:
            cells[c] = v.is_boolean() ? std::int64_t{v.get<bool>()} : v.get<std::int64_t>();
            break;
          case run::ColumnType::real:
            cells[c] = v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN();
            break;
        }
      }
      writer->append(cells);
    }
    writer->flush();
  }
  pending.commit();
}

void write_sweep_table(const std::filesystem::path& dir, const Table& table) {
  write_csv_table(dir / "sweep.csv", table);
  write_hdf5_table(dir / "sweep.h5", "sweep", table);
}

}  // namespace lockworm::sweep
