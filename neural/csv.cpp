#include "neural/csv.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <sstream>

namespace lockworm::neural {
namespace {

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ", ") + item;
  return out;
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  std::vector<CsvRecord> records() {
    std::vector<CsvRecord> out;
    while (!at_end()) out.push_back(record());
    return out;
  }

 private:
  CsvRecord record() {
    if (peek() == '\n' || peek() == '\r') fail(line_, "empty line; allowed: one record per line, no blank lines");
    CsvRecord rec{line_, {}};
    rec.fields.push_back(field());
    while (!at_end() && peek() == ',') {
      ++pos_;
      rec.fields.push_back(field());
    }
    end_of_line();
    return rec;
  }

  std::string field() { return !at_end() && peek() == '"' ? quoted_field() : plain_field(); }

  std::string plain_field() {
    std::string out;
    while (!at_end() && peek() != ',' && peek() != '\n' && peek() != '\r') {
      if (peek() == '"')
        fail(line_, "quote inside an unquoted field; allowed: quotes around a whole field, doubled (\"\") inside it");
      out += text_[pos_++];
    }
    return out;
  }

  std::string quoted_field() {
    const int opened_on = line_;
    ++pos_;
    std::string out;
    for (;;) {
      if (at_end())
        fail(opened_on, "quoted field is never closed; allowed: a closing quote before the end of the file");
      const char c = text_[pos_++];
      if (c == '"') {
        if (at_end() || peek() != '"') break;
        ++pos_;
      } else if (c == '\n') {
        ++line_;
      }
      out += c;
    }
    if (!at_end() && peek() != ',' && peek() != '\n' && peek() != '\r') {
      // A missing closing quote pairs with the next quote in the file, so
      // the fault shows lines later; the opening line is the likely culprit.
      if (line_ != opened_on)
        fail(opened_on, "the quoted field opened on this line runs on to line " + std::to_string(line_) +
                            " and has text after its closing quote there; allowed: a closing quote, then a comma "
                            "or the end of the line");
      fail(line_, "text after a closing quote; allowed: a comma or the end of the line right after it");
    }
    return out;
  }

  void end_of_line() {
    if (at_end()) return;
    if (peek() == '\r') {
      ++pos_;
      if (at_end() || peek() != '\n') fail(line_, "carriage return without a line feed; allowed: LF or CRLF line ends");
    }
    ++pos_;
    ++line_;
  }

  bool at_end() const { return pos_ >= text_.size(); }
  char peek() const { return text_[pos_]; }
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw CsvError(source_ + ":" + std::to_string(line) + ": " + what);
  }

  std::string_view text_;
  const std::string& source_;
  std::size_t pos_ = 0;
  int line_ = 1;
};

}  // namespace

std::vector<std::size_t> CsvTable::columns(std::initializer_list<std::string_view> names) const {
  std::vector<std::size_t> out;
  for (std::string_view name : names) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      std::string wanted;
      for (std::string_view n : names) wanted += (wanted.empty() ? "" : ", ") + std::string(n);
      throw CsvError(source + ":1: header has no column '" + std::string(name) + "' (it has " + joined(header) +
                     "); allowed: a header naming " + wanted + ", in any order");
    }
    out.push_back(static_cast<std::size_t>(it - header.begin()));
  }
  return out;
}

std::string CsvTable::where(const CsvRecord& record) const { return source + ":" + std::to_string(record.line) + ": "; }

CsvTable parse_csv(std::string_view text, const std::string& source) {
  // Spreadsheet exports often start with a UTF-8 byte-order mark; it is not
  // part of the first column's name.
  constexpr std::string_view kBom = "\xEF\xBB\xBF";
  if (text.substr(0, kBom.size()) == kBom) text.remove_prefix(kBom.size());

  std::vector<CsvRecord> all = Parser(text, source).records();
  if (all.empty()) throw CsvError(source + ":1: empty file; allowed: a header row, then one record per line");

  CsvTable table;
  table.source = source;
  table.header = std::move(all.front().fields);
  for (std::size_t i = 0; i < table.header.size(); ++i)
    if (std::find(table.header.begin(), table.header.begin() + static_cast<std::ptrdiff_t>(i), table.header[i]) !=
        table.header.begin() + static_cast<std::ptrdiff_t>(i))
      throw CsvError(source + ":1: column '" + table.header[i] + "' appears twice; allowed: distinct column names");

  for (auto it = std::next(all.begin()); it != all.end(); ++it) {
    if (it->fields.size() != table.header.size())
      throw CsvError(source + ":" + std::to_string(it->line) + ": record has " + std::to_string(it->fields.size()) +
                     " fields; allowed: " + std::to_string(table.header.size()) + ", as in the header (" +
                     joined(table.header) + ")");
    table.records.push_back(std::move(*it));
  }
  return table;
}

CsvTable read_csv(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw CsvError(file.string() + ": cannot open the file (missing or unreadable)");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw CsvError(file.string() + ": read error");
  return parse_csv(text.str(), file.string());
}

}  // namespace lockworm::neural
