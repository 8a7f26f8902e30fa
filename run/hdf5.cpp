#include "run/hdf5.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <limits>
#include <sstream>
#include <type_traits>
#include <utility>

namespace lockworm::run {

namespace fs = std::filesystem;

namespace {

static_assert(std::is_same_v<hid_t, std::int64_t> || sizeof(hid_t) == sizeof(std::int64_t));

// Rows per chunk: about 256 KiB of float64 (a few hundred rows of the
// connectome's neurons, a few thousand of a small worm's trajectory), large
// enough to compress well, small enough that a chunk is cheap to buffer.
constexpr std::size_t kChunkBytes = 256 * 1024;
std::size_t chunk_rows(std::size_t columns) {
  return std::clamp<std::size_t>(kChunkBytes / (8 * std::max<std::size_t>(columns, 1)), 16, 65536);
}

// HDF5 reports errors on a stack of its own and, by default, prints it; the
// caller gets an OutputError instead, with the innermost message (the
// cause: "file write failed ... File too large", "unable to open file").
std::string hdf5_reason() {
  std::string deepest;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* e, void* out) -> herr_t {
        if (n == 0 && e->desc) *static_cast<std::string*>(out) = e->desc;
        return 0;
      },
      &deepest);
  H5Eclear2(H5E_DEFAULT);
  if (deepest.empty()) return "HDF5 error";
  // A failed system call's description holds the time and buffer addresses;
  // the system's message is the part that says why.
  const std::string tag = "error message = '";
  if (const std::size_t at = deepest.find(tag); at != std::string::npos) {
    const std::size_t from = at + tag.size(), to = deepest.find('\'', from);
    return deepest.substr(0, deepest.find(':')) + ": " + deepest.substr(from, to - from);
  }
  return deepest;
}

// Before HDF5's first call: no error stacks printed (errors are
// OutputErrors), and no closing at exit of a file whose write failed (the
// staging folder it is in goes anyway; HDF5 1.10 crashes closing it then).
void quiet_hdf5() {
  static const bool once = [] {
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)once;
}

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw OutputError(where + ": " + what + " (" + hdf5_reason() + ")");
}

// One HDF5 identifier, closed with its own close function.
class Id {
 public:
  Id() = default;
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Id(Id&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), close_(o.close_) {}
  Id& operator=(Id&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      close_ = o.close_;
    }
    return *this;
  }
  ~Id() { reset(); }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now; false when HDF5 says it failed.
  bool close() {
    if (id_ < 0) return true;
    const bool ok = close_(std::exchange(id_, H5I_INVALID_HID)) >= 0;
    return ok;
  }

 private:
  void reset() {
    if (id_ >= 0) close_(std::exchange(id_, H5I_INVALID_HID));
  }
  hid_t id_ = H5I_INVALID_HID;
  herr_t (*close_)(hid_t) = nullptr;
};

Id checked(hid_t id, herr_t (*close)(hid_t), const std::string& where, const std::string& what) {
  if (id < 0) fail(where, what);
  return {id, close};
}

void check(herr_t status, const std::string& where, const std::string& what) {
  if (status < 0) fail(where, what);
}

Id text_type(const std::string& where) {
  Id t = checked(H5Tcopy(H5T_C_S1), H5Tclose, where, "cannot make a string type");
  check(H5Tset_size(t.get(), H5T_VARIABLE), where, "cannot make a string type");
  check(H5Tset_cset(t.get(), H5T_CSET_UTF8), where, "cannot make a string type");
  return t;
}

// The in-memory record of a compound table: a member per column, each
// 8 bytes (float64, int64 or a char* of a variable-length string).
Id compound_type(const std::vector<Column>& columns, const std::string& where) {
  Id t = checked(H5Tcreate(H5T_COMPOUND, 8 * columns.size()), H5Tclose, where, "cannot make the row type");
  Id text = text_type(where);
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const hid_t member = columns[c].type == ColumnType::text      ? text.get()
                         : columns[c].type == ColumnType::integer ? H5T_NATIVE_INT64
                                                                  : H5T_NATIVE_DOUBLE;
    check(H5Tinsert(t.get(), columns[c].name.c_str(), 8 * c, member), where,
          "cannot add column '" + columns[c].name + "' to the row type");
  }
  return t;
}

void write_string_array(hid_t object, const char* name, const std::vector<std::string>& values,
                        const std::string& where) {
  std::vector<const char*> pointers;
  for (const std::string& v : values) pointers.push_back(v.c_str());
  const hsize_t n = values.size();
  Id space = checked(H5Screate_simple(1, &n, nullptr), H5Sclose, where, "cannot make an attribute");
  Id type = text_type(where);
  Id attr = checked(H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose, where,
                    std::string("cannot create attribute ") + name);
  check(H5Awrite(attr.get(), type.get(), pointers.data()), where, std::string("cannot write attribute ") + name);
}

std::vector<std::string> read_string_array(hid_t object, const char* name, const std::string& where) {
  if (H5Aexists(object, name) <= 0)
    throw OutputError(where + ": no attribute '" + name +
                      "'; allowed: a table lockworm writes (attributes columns and units)");
  Id attr = checked(H5Aopen(object, name, H5P_DEFAULT), H5Aclose, where, std::string("cannot open attribute ") + name);
  Id space = checked(H5Aget_space(attr.get()), H5Sclose, where, std::string("cannot read attribute ") + name);
  Id file_type = checked(H5Aget_type(attr.get()), H5Tclose, where, std::string("cannot read attribute ") + name);
  if (H5Sget_simple_extent_ndims(space.get()) != 1 || H5Tget_class(file_type.get()) != H5T_STRING ||
      H5Tis_variable_str(file_type.get()) <= 0)
    throw OutputError(where + ": attribute '" + name + "' is not an array of strings");
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space.get(), &n, nullptr);
  std::vector<char*> pointers(n, nullptr);
  Id type = text_type(where);
  check(H5Aread(attr.get(), type.get(), pointers.data()), where, std::string("cannot read attribute ") + name);
  std::vector<std::string> values;
  for (char* p : pointers) values.emplace_back(p ? p : "");
  H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, pointers.data());
  return values;
}

std::string number_text(double v) {
  if (std::isnan(v)) return "";
  std::ostringstream s;
  s << std::setprecision(9) << v;
  return s.str();
}

}  // namespace

struct Hdf5File::Shared {
  fs::path file;
  Id id;
};

namespace {

// A cell as buffered until its chunk is written (a text cell's view may not
// outlive append()).
using OwnedCell = std::variant<std::monostate, double, std::int64_t, std::string>;

// One table: rows are buffered a chunk at a time and written as a block,
// so every chunk is compressed once.
class Hdf5Table final : public TableWriter {
 public:
  Hdf5Table(std::shared_ptr<Hdf5File::Shared> file, const std::string& name, const std::vector<Column>& columns)
      : file_(std::move(file)),
        path_(file_->file.string() + ":/" + name),
        where_(path_.string()),
        columns_(columns),
        numeric_(std::all_of(columns.begin(), columns.end(),
                             [](const Column& c) { return c.type == ColumnType::real; })),
        chunk_(chunk_rows(columns.size())) {
    if (columns.empty()) throw std::logic_error(where_ + ": a table needs a column");
    const hsize_t width = columns.size();
    const hsize_t dims[2] = {0, width}, max[2] = {H5S_UNLIMITED, width}, chunk[2] = {chunk_, width};
    const int rank = numeric_ ? 2 : 1;
    Id space = checked(H5Screate_simple(rank, dims, max), H5Sclose, where_, "cannot make the dataspace");
    Id dcpl = checked(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, where_, "cannot make the dataset properties");
    check(H5Pset_chunk(dcpl.get(), rank, chunk), where_, "cannot set the chunk size");
    // Byte shuffling first: float64 columns that change slowly then deflate
    // far better.
    check(H5Pset_shuffle(dcpl.get()), where_, "cannot set the shuffle filter");
    check(H5Pset_deflate(dcpl.get(), 4), where_, "cannot set deflate");
    // No creation or modification time in the object header: the same run
    // gives the same bytes.
    check(H5Pset_obj_track_times(dcpl.get(), false), where_, "cannot turn off timestamps");
    if (numeric_) {
      // What a chunk holds past the last row (never read) is defined, not
      // whatever the buffer held.
      const double nan = std::numeric_limits<double>::quiet_NaN();
      check(H5Pset_fill_value(dcpl.get(), H5T_NATIVE_DOUBLE, &nan), where_, "cannot set the fill value");
      type_ = Id(H5Tcopy(H5T_NATIVE_DOUBLE), H5Tclose);
    } else {
      type_ = compound_type(columns, where_);
    }
    dataset_ = checked(H5Dcreate2(file_->id.get(), name.c_str(), numeric_ ? H5T_IEEE_F64LE : type_.get(), space.get(),
                                  H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                       H5Dclose, where_, "cannot create the dataset");
    std::vector<std::string> names, units;
    for (const Column& c : columns) {
      names.push_back(c.name);
      units.push_back(c.unit);
    }
    write_string_array(dataset_.get(), "columns", names, where_);
    write_string_array(dataset_.get(), "units", units, where_);
  }

  void append(std::span<const Cell> row) override {
    check_width(row.size());
    if (numeric_) {
      for (const Cell& cell : row) values_.push_back(std::visit(
          [&](const auto& v) -> double {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, double>) return v;
            else if constexpr (std::is_same_v<T, std::int64_t>) return static_cast<double>(v);
            else if constexpr (std::is_same_v<T, std::monostate>) return std::numeric_limits<double>::quiet_NaN();
            else throw std::logic_error(where_ + ": a text cell in a table of numbers");
          },
          cell));
    } else {
      for (std::size_t c = 0; c < row.size(); ++c) cells_.push_back(owned(row[c], columns_[c]));
    }
    row_added();
  }

  void append(double first, std::span<const double> rest) override {
    check_width(1 + rest.size());
    if (numeric_) {
      values_.push_back(first);
      values_.insert(values_.end(), rest.begin(), rest.end());
    } else {
      cells_.push_back(owned(first, columns_[0]));
      for (std::size_t c = 0; c < rest.size(); ++c) cells_.push_back(owned(rest[c], columns_[c + 1]));
    }
    row_added();
  }

  WriterPosition flush() override {
    write_buffered();
    check(H5Dflush(dataset_.get()), where_, "write failed (is the disk full, or a file-size limit reached?)");
    return {written_, 0};
  }

  const fs::path& file() const override { return path_; }

 private:
  void check_width(std::size_t cells) const {
    if (cells != columns_.size())
      throw std::logic_error(where_ + ": row of " + std::to_string(cells) + " cells, not " +
                             std::to_string(columns_.size()));
  }

  OwnedCell owned(const Cell& cell, const Column& column) const {
    const bool ok = std::visit(
        [&](const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, std::monostate>) return column.type != ColumnType::integer;
          else if constexpr (std::is_same_v<T, double>) return column.type == ColumnType::real;
          else if constexpr (std::is_same_v<T, std::int64_t>) return column.type != ColumnType::text;
          else return column.type == ColumnType::text;
        },
        cell);
    if (!ok) throw std::logic_error(where_ + ": a cell of column " + column.name + " of the wrong type");
    return std::visit(
        [](const auto& v) -> OwnedCell {
          if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string_view>) return std::string(v);
          else return v;
        },
        cell);
  }

  void row_added() {
    ++buffered_;
    if (buffered_ == chunk_) write_buffered();
  }

  // Extends the dataset by the buffered rows and writes them as one block.
  void write_buffered() {
    if (buffered_ == 0) return;
    const hsize_t width = columns_.size();
    const hsize_t extent[2] = {written_ + buffered_, width};
    check(H5Dset_extent(dataset_.get(), extent), where_, "cannot extend the dataset");
    Id file_space = checked(H5Dget_space(dataset_.get()), H5Sclose, where_, "cannot select rows");
    const hsize_t start[2] = {written_, 0}, count[2] = {buffered_, width};
    check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), where_,
          "cannot select rows");
    Id memory_space =
        checked(H5Screate_simple(numeric_ ? 2 : 1, count, nullptr), H5Sclose, where_, "cannot select rows");
    const std::string failed = "write failed (is the disk full, or a file-size limit reached?)";
    if (numeric_) {
      check(H5Dwrite(dataset_.get(), type_.get(), memory_space.get(), file_space.get(), H5P_DEFAULT, values_.data()),
            where_, failed);
      values_.clear();
    } else {
      // Each member 8 bytes: the double, the int64 or the text's pointer.
      std::vector<unsigned char> records(cells_.size() * 8, 0);
      for (std::size_t i = 0; i < cells_.size(); ++i) {
        unsigned char* at = records.data() + 8 * i;
        std::visit(
            [&](const auto& v) {
              using T = std::decay_t<decltype(v)>;
              if constexpr (std::is_same_v<T, std::string>) {
                const char* p = v.c_str();
                std::memcpy(at, &p, sizeof p);
              } else if constexpr (std::is_same_v<T, std::monostate>) {
                if (columns_[i % columns_.size()].type == ColumnType::real) {
                  const double nan = std::numeric_limits<double>::quiet_NaN();
                  std::memcpy(at, &nan, sizeof nan);
                } else {
                  const char* empty = "";
                  std::memcpy(at, &empty, sizeof empty);
                }
              } else {
                std::memcpy(at, &v, sizeof v);
              }
            },
            cells_[i]);
      }
      check(H5Dwrite(dataset_.get(), type_.get(), memory_space.get(), file_space.get(), H5P_DEFAULT, records.data()),
            where_, failed);
      cells_.clear();
    }
    written_ += buffered_;
    buffered_ = 0;
  }

  std::shared_ptr<Hdf5File::Shared> file_;
  fs::path path_;
  std::string where_;
  std::vector<Column> columns_;
  bool numeric_;
  hsize_t chunk_;
  Id type_;  // the rows' type in memory
  Id dataset_;
  std::vector<double> values_;   // buffered rows of a table of numbers
  std::vector<OwnedCell> cells_;  // buffered rows of a compound table
  hsize_t buffered_ = 0;
  hsize_t written_ = 0;
};

}  // namespace

Hdf5File::Hdf5File(std::shared_ptr<Shared> shared) : shared_(std::move(shared)) {}
Hdf5File::Hdf5File(Hdf5File&&) noexcept = default;
Hdf5File& Hdf5File::operator=(Hdf5File&&) noexcept = default;
Hdf5File::~Hdf5File() = default;

Hdf5File Hdf5File::create(const fs::path& file) {
  quiet_hdf5();
  const std::string where = file.string();
  Id fcpl = checked(H5Pcreate(H5P_FILE_CREATE), H5Pclose, where, "cannot make the file properties");
  // The root group without timestamps too (datasets set their own).
  check(H5Pset_obj_track_times(fcpl.get(), false), where, "cannot turn off timestamps");
  auto shared = std::make_shared<Shared>();
  shared->file = file;
  shared->id = checked(H5Fcreate(where.c_str(), H5F_ACC_TRUNC, fcpl.get(), H5P_DEFAULT), H5Fclose, where,
                       "cannot be created");
  return Hdf5File(std::move(shared));
}

Hdf5File Hdf5File::open(const fs::path& file) {
  quiet_hdf5();
  const std::string where = file.string();
  if (!fs::exists(file)) throw OutputError(where + ": cannot be read (missing?)");
  if (H5Fis_hdf5(where.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw OutputError(where + ": not an HDF5 file; allowed: the run.h5 lockworm run writes with run.format \"hdf5\"");
  }
  auto shared = std::make_shared<Shared>();
  shared->file = file;
  shared->id = checked(H5Fopen(where.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, where, "cannot be opened");
  return Hdf5File(std::move(shared));
}

const fs::path& Hdf5File::path() const { return shared_->file; }

void Hdf5File::set_attribute(const std::string& name, const std::string& text) {
  const std::string where = shared_->file.string();
  Id space = checked(H5Screate(H5S_SCALAR), H5Sclose, where, "cannot make an attribute");
  Id type = text_type(where);
  Id attr = checked(H5Acreate2(shared_->id.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                    H5Aclose, where, "cannot create attribute " + name);
  const char* p = text.c_str();
  check(H5Awrite(attr.get(), type.get(), &p), where, "cannot write attribute " + name);
}

std::string Hdf5File::attribute(const std::string& name) const {
  const std::string where = shared_->file.string();
  if (H5Aexists(shared_->id.get(), name.c_str()) <= 0)
    throw OutputError(where + ": no root attribute '" + name + "'");
  Id attr = checked(H5Aopen(shared_->id.get(), name.c_str(), H5P_DEFAULT), H5Aclose, where,
                    "cannot open attribute " + name);
  Id file_type = checked(H5Aget_type(attr.get()), H5Tclose, where, "cannot read attribute " + name);
  if (H5Tget_class(file_type.get()) != H5T_STRING || H5Tis_variable_str(file_type.get()) <= 0)
    throw OutputError(where + ": root attribute '" + name + "' is not a string");
  Id type = text_type(where);
  char* p = nullptr;
  check(H5Aread(attr.get(), type.get(), &p), where, "cannot read attribute " + name);
  std::string text = p ? p : "";
  H5free_memory(p);
  return text;
}

bool Hdf5File::has_dataset(const std::string& name) const {
  const htri_t link = H5Lexists(shared_->id.get(), name.c_str(), H5P_DEFAULT);
  H5Eclear2(H5E_DEFAULT);
  return link > 0;
}

std::unique_ptr<TableWriter> Hdf5File::create_table(const std::string& name, const std::vector<Column>& columns) {
  return std::make_unique<Hdf5Table>(shared_, name, columns);
}

void Hdf5File::close() {
  if (!shared_ || !shared_->id.valid()) return;
  const std::string where = shared_->file.string();
  check(H5Fflush(shared_->id.get(), H5F_SCOPE_GLOBAL), where,
        "write failed (is the disk full, or a file-size limit reached?)");
  if (!shared_->id.close()) fail(where, "write failed when closing (is the disk full, or a file-size limit reached?)");
}

struct Hdf5TableReader::Impl {
  std::shared_ptr<Hdf5File::Shared> file;
  std::string where;
  Id dataset;
  Id type;  // rows in memory
  std::vector<Column> columns;
  bool numeric = true;
  hsize_t rows = 0;
  hsize_t next = 0;          // the next row to hand out
  hsize_t block_start = 0;   // the first row in the buffer
  hsize_t block_rows = 0;    // rows in the buffer
  hsize_t block_capacity = 0;
  std::vector<double> values;          // a block of a table of numbers
  std::vector<unsigned char> records;  // a block of a compound table
  std::vector<std::vector<std::string>> texts;  // that block as text

  void read_block() {
    block_start = next;
    block_rows = std::min(block_capacity, rows - next);
    const hsize_t width = columns.size();
    Id file_space = checked(H5Dget_space(dataset.get()), H5Sclose, where, "cannot select rows");
    const hsize_t start[2] = {block_start, 0}, count[2] = {block_rows, width};
    check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), where,
          "cannot select rows");
    Id memory_space = checked(H5Screate_simple(numeric ? 2 : 1, count, nullptr), H5Sclose, where, "cannot select rows");
    if (numeric) {
      values.resize(block_rows * width);
      check(H5Dread(dataset.get(), type.get(), memory_space.get(), file_space.get(), H5P_DEFAULT, values.data()), where,
            "cannot read rows");
      return;
    }
    records.assign(block_rows * width * 8, 0);
    check(H5Dread(dataset.get(), type.get(), memory_space.get(), file_space.get(), H5P_DEFAULT, records.data()), where,
          "cannot read rows");
    texts.assign(block_rows, std::vector<std::string>(width));
    for (hsize_t r = 0; r < block_rows; ++r)
      for (std::size_t c = 0; c < width; ++c) {
        const unsigned char* at = records.data() + 8 * (r * width + c);
        std::string& text = texts[r][c];
        if (columns[c].type == ColumnType::text) {
          const char* p = nullptr;
          std::memcpy(&p, at, sizeof p);
          text = p ? p : "";
        } else if (columns[c].type == ColumnType::integer) {
          std::int64_t v = 0;
          std::memcpy(&v, at, sizeof v);
          text = std::to_string(v);
        } else {
          double v = 0.0;
          std::memcpy(&v, at, sizeof v);
          text = number_text(v);
        }
      }
    H5Dvlen_reclaim(type.get(), memory_space.get(), H5P_DEFAULT, records.data());
  }

  // The buffer holds row `next`.
  bool advance() {
    if (next >= rows) return false;
    if (next >= block_start + block_rows) read_block();
    return true;
  }
};

Hdf5TableReader::Hdf5TableReader(const Hdf5File& file, const std::string& name) : impl_(std::make_unique<Impl>()) {
  Impl& t = *impl_;
  t.file = file.shared_;
  t.where = file.path().string() + ":/" + name;
  if (!file.has_dataset(name)) throw OutputError(t.where + ": no such dataset");
  t.dataset = checked(H5Dopen2(t.file->id.get(), name.c_str(), H5P_DEFAULT), H5Dclose, t.where, "cannot be opened");
  const std::vector<std::string> names = read_string_array(t.dataset.get(), "columns", t.where);
  const std::vector<std::string> units = read_string_array(t.dataset.get(), "units", t.where);
  if (units.size() != names.size())
    throw OutputError(t.where + ": " + std::to_string(units.size()) + " units for " + std::to_string(names.size()) +
                      " columns; allowed: one unit per column");
  Id file_type = checked(H5Dget_type(t.dataset.get()), H5Tclose, t.where, "cannot read its type");
  Id space = checked(H5Dget_space(t.dataset.get()), H5Sclose, t.where, "cannot read its shape");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  hsize_t dims[2] = {0, 0};
  if (rank == 1 || rank == 2) H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  const H5T_class_t kind = H5Tget_class(file_type.get());
  for (std::size_t c = 0; c < names.size(); ++c) t.columns.push_back({names[c], units[c], ColumnType::real});
  if (kind == H5T_FLOAT && rank == 2 && dims[1] == names.size()) {
    t.numeric = true;
    t.type = Id(H5Tcopy(H5T_NATIVE_DOUBLE), H5Tclose);
  } else if (kind == H5T_COMPOUND && rank == 1 &&
             H5Tget_nmembers(file_type.get()) == static_cast<int>(names.size())) {
    t.numeric = false;
    for (std::size_t c = 0; c < names.size(); ++c) {
      const H5T_class_t member = H5Tget_member_class(file_type.get(), static_cast<unsigned>(c));
      if (member == H5T_STRING) t.columns[c].type = ColumnType::text;
      else if (member == H5T_INTEGER) t.columns[c].type = ColumnType::integer;
      else if (member != H5T_FLOAT)
        throw OutputError(t.where + ": column " + names[c] + " is neither a number nor a text");
    }
    t.type = compound_type(t.columns, t.where);
  } else {
    throw OutputError(t.where + ": not a table lockworm writes; allowed: a 2-D float64 dataset with one column per "
                      "name in its 'columns' attribute, or a 1-D compound one with a member per column");
  }
  t.rows = dims[0];
  t.block_capacity = chunk_rows(names.size());
}

Hdf5TableReader::~Hdf5TableReader() = default;

const std::string& Hdf5TableReader::where() const { return impl_->where; }
const std::vector<Column>& Hdf5TableReader::columns() const { return impl_->columns; }
std::uint64_t Hdf5TableReader::rows() const { return impl_->rows; }

bool Hdf5TableReader::next(std::vector<double>& values) {
  Impl& t = *impl_;
  if (!t.numeric) throw OutputError(t.where + ": a table with text columns, not of numbers only");
  if (!t.advance()) return false;
  const std::size_t width = t.columns.size();
  const auto* row = t.values.data() + (t.next - t.block_start) * width;
  values.assign(row, row + width);
  ++t.next;
  return true;
}

bool Hdf5TableReader::next_text(std::vector<std::string>& fields) {
  Impl& t = *impl_;
  if (!t.advance()) return false;
  const std::size_t width = t.columns.size();
  if (t.numeric) {
    fields.resize(width);
    const auto* row = t.values.data() + (t.next - t.block_start) * width;
    for (std::size_t c = 0; c < width; ++c) fields[c] = number_text(row[c]);
  } else {
    fields = t.texts[t.next - t.block_start];
  }
  ++t.next;
  return true;
}

}  // namespace lockworm::run
