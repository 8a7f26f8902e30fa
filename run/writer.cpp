#include "run/writer.hpp"

#include <charconv>
#include <fstream>
#include <iomanip>
#include <system_error>
#include <type_traits>

namespace lockworm::run {

namespace fs = std::filesystem;

namespace {

// A file opened for appending, with a buffer large enough that a row of the
// connectome's neurons (about 3 KB) is one write, not many.
class AppendFile {
 public:
  AppendFile(const fs::path& file, bool fresh) : file_(file), buffer_(1 << 16) {
    out_.rdbuf()->pubsetbuf(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    // Not ios::app: its tellp() is not the end of the file until written to.
    out_.open(file, std::ios::binary | std::ios::out | (fresh ? std::ios::trunc : std::ios::in));
    if (out_) out_.seekp(0, std::ios::end);
    if (!out_) throw OutputError(file.string() + ": cannot be opened for writing");
  }
  std::ofstream& out() { return out_; }
  const fs::path& file() const { return file_; }
  std::uint64_t flush() {
    out_.flush();
    check();
    return static_cast<std::uint64_t>(out_.tellp());
  }
  // A row that could not be written (the disk is full, a file-size limit)
  // ends the run there, not at the next flush, which may be an hour away.
  void check() const {
    if (!out_) throw OutputError(file_.string() + ": write failed (is the disk full, or a file-size limit reached?)");
  }

 private:
  fs::path file_;
  std::vector<char> buffer_;
  std::ofstream out_;
};

// A table in one file, appended to.
class FileTable : public TableWriter {
 public:
  FileTable(const fs::path& file, const WriterPosition* at) : file_(file, at == nullptr), rows_(at ? at->rows : 0) {}
  WriterPosition flush() override { return {rows_, file_.flush()}; }
  const fs::path& file() const override { return file_.file(); }

 protected:
  AppendFile file_;
  std::uint64_t rows_;
};

// A text cell as RFC 4180 has it: quoted, with its quotes doubled, only
// when it holds a comma, a quote or a line break (an error message, a JSON
// list in a sweep table), so every other cell is written as it is.
void write_text(std::ostream& out, std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) {
    out << text;
    return;
  }
  out << '"';
  for (const char c : text) out << (c == '"' ? "\"\"" : std::string_view(&c, 1));
  out << '"';
}

// A number as the stream at precision 9 writes it (printf's %.9g: to_chars
// in general format is specified as printf's), without the stream's
// formatting machinery: a row of the connectome's 300 voltages is formatted
// at every recorded step.
void write_number(std::ofstream& out, double v) {
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 9);
  out.write(buf, r.ptr - buf);
}

class CsvTable final : public FileTable {
 public:
  CsvTable(const fs::path& file, const std::vector<std::string>& columns, const WriterPosition* at)
      : FileTable(file, at) {
    file_.out() << std::setprecision(9);
    if (at) return;
    for (std::size_t c = 0; c < columns.size(); ++c) file_.out() << (c > 0 ? "," : "") << columns[c];
    file_.out() << '\n';
  }
  void append(std::span<const Cell> row) override {
    std::ofstream& out = file_.out();
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c > 0) out << ',';
      std::visit(
          [&](const auto& v) {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, std::string_view>) write_text(out, v);
            else if constexpr (!std::is_same_v<T, std::monostate>) out << v;
          },
          row[c]);
    }
    out << '\n';
    file_.check();
    ++rows_;
  }
  void append(double first, std::span<const double> rest) override {
    std::ofstream& out = file_.out();
    write_number(out, first);
    for (const double v : rest) {
      out.put(',');
      write_number(out, v);
    }
    out.put('\n');
    file_.check();
    ++rows_;
  }
};

class F64Table final : public FileTable {
 public:
  F64Table(const fs::path& file, std::size_t columns, const WriterPosition* at)
      : FileTable(file, at), columns_(columns) {}
  void append(std::span<const Cell>) override {
    throw std::logic_error(file_.file().string() + ": an f64 table takes rows of numbers only");
  }
  void append(double first, std::span<const double> rest) override {
    if (1 + rest.size() != columns_)
      throw std::logic_error(file_.file().string() + ": row of " + std::to_string(1 + rest.size()) + " values, not " +
                             std::to_string(columns_));
    file_.out().write(reinterpret_cast<const char*>(&first), sizeof first);
    file_.out().write(reinterpret_cast<const char*>(rest.data()), static_cast<std::streamsize>(rest.size_bytes()));
    file_.check();
    ++rows_;
  }

 private:
  std::size_t columns_;
};

std::unique_ptr<TableWriter> open_table(TableFormat format, const fs::path& file,
                                        const std::vector<std::string>& columns, const WriterPosition* at) {
  if (format == TableFormat::f64) return std::make_unique<F64Table>(file, columns.size(), at);
  return std::make_unique<CsvTable>(file, columns, at);
}

}  // namespace

std::vector<std::string> column_names(const std::vector<Column>& columns) {
  std::vector<std::string> names;
  for (const Column& c : columns) names.push_back(c.name);
  return names;
}

std::unique_ptr<TableWriter> create_table(TableFormat format, const fs::path& file,
                                          const std::vector<std::string>& columns) {
  return open_table(format, file, columns, nullptr);
}

void check_table(const fs::path& file, WriterPosition at) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec)
    throw OutputError(file.string() + ": missing from the checkpoint's staging folder (" + ec.message() +
                      "); the checkpoint needs its outputs so far");
  if (size < at.bytes)
    throw OutputError(file.string() + ": " + std::to_string(size) + " bytes, fewer than the " +
                      std::to_string(at.bytes) + " the checkpoint wrote; the staging folder is damaged");
}

std::unique_ptr<TableWriter> reopen_table(TableFormat format, const fs::path& file,
                                          const std::vector<std::string>& columns, WriterPosition at) {
  check_table(file, at);
  // What the stopped run wrote after its checkpoint is written again.
  std::error_code ec;
  fs::resize_file(file, at.bytes, ec);
  if (ec) throw OutputError(file.string() + ": cannot be cut back to the checkpoint (" + ec.message() + ")");
  return open_table(format, file, columns, &at);
}

void read_f64_rows(const fs::path& file, std::size_t columns, const std::function<bool(std::span<const double>)>& row) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw OutputError(file.string() + ": cannot be read");
  std::vector<double> values(columns);
  const auto bytes = static_cast<std::streamsize>(columns * sizeof(double));
  while (in.read(reinterpret_cast<char*>(values.data()), bytes))
    if (!row(values)) return;
  if (in.gcount() != 0) throw OutputError(file.string() + ": ends inside a record");
}

}  // namespace lockworm::run
