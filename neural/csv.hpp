// A small RFC 4180 reader for the data tables the project reads (the
// connectome CSVs): comma-separated fields, fields in double quotes may hold
// commas, line breaks and doubled quotes (`""` is one `"`), the first record
// is the header, LF or CRLF line endings. Every record keeps the 1-based line
// on which it starts, so that whoever checks the values can point at the line.
// Structural faults (a stray quote, an unterminated quoted field, a record
// with a different number of fields than the header) raise CsvError with a
// message "FILE:LINE: what is wrong; allowed: ...".
#pragma once

#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace lockworm::neural {

struct CsvError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CsvRecord {
  int line = 0;  // 1-based line of the record's first character
  std::vector<std::string> fields;
};

struct CsvTable {
  std::string source;               // file name as given, for messages
  std::vector<std::string> header;  // from line 1
  std::vector<CsvRecord> records;   // the data records, header excluded

  // Indices of the named header columns, in the order asked, or CsvError
  // naming line 1 and every column the caller needs. Extra columns are fine.
  std::vector<std::size_t> columns(std::initializer_list<std::string_view> names) const;
  // "SOURCE:LINE: " for messages about one record's values.
  std::string where(const CsvRecord& record) const;
};

CsvTable read_csv(const std::filesystem::path& file);
// `source` stands in for the file name in messages.
CsvTable parse_csv(std::string_view text, const std::string& source);

}  // namespace lockworm::neural
