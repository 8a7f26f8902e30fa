#include "sweep/table.hpp"

#include "run/atomic_file.hpp"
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

void write_sweep_table(const std::filesystem::path& dir, const Table& table) {
  write_csv_table(dir / "sweep.csv", table);
}

}  // namespace lockworm::sweep
