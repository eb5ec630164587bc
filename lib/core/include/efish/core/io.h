// File output that never leaves a half-written file: everything is written to a temporary file
// beside the target and renamed over it when complete. CSV files carry units in their header.
#pragma once

#include <filesystem>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace efish {

/// Writes `contents` to `path` atomically (temporary file + rename). Creates parent folders.
/// Throws InputError naming the path when it cannot be written.
void WriteFileAtomic(const std::filesystem::path& path, const std::string& contents);

/// Makes the output folder `out` and checks it can be written (an InputError naming it
/// otherwise), before a long command starts rather than after; then removes the files of
/// `owned` a previous command left there, so that no stale output stays beside new ones.
void PrepareOutputFolder(const std::filesystem::path& out,
                         std::initializer_list<const char*> owned);

/// Reads a whole text file; throws InputError naming the path when it cannot be read, and naming
/// the line when it is not UTF-8 (RequireUtf8). A UTF-8 byte-order mark at the start is dropped.
std::string ReadTextFile(const std::filesystem::path& path);

/// Throws InputError "SOURCE:LINE: not UTF-8 text (byte 0xE9 at column 12) ..." at the first
/// byte of `text` that does not belong to a well-formed UTF-8 sequence (overlong forms, UTF-16
/// surrogates and code points above U+10FFFF included): Latin-1 names would otherwise reach the
/// JSON outputs and fail there, after the work.
void RequireUtf8(std::string_view text, const std::string& source);

/// The first byte of `text` outside a well-formed UTF-8 sequence: its 1-based line and column,
/// and the message's middle ("byte 0xE9 at column 12"); none when all of it is UTF-8.
struct Utf8Problem {
  std::size_t line = 0, column = 0;
  std::string what;
};
std::optional<Utf8Problem> FindNonUtf8(std::string_view text);

/// Writes a JSON document (pretty printed) atomically.
void WriteJson(const std::filesystem::path& path, const nlohmann::json& json);

/// A CSV table built in memory and written atomically by Save(). Column names carry their
/// unit as a suffix (`t_s`, `I1_A`, `x_m`); the constructor rejects duplicates.
class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> columns);

  /// Appends one row; its size must match the number of columns.
  void AddRow(const std::vector<double>& row);
  void Reserve(std::size_t rows) { data_.reserve(rows * columns_.size()); }

  std::size_t rows() const { return columns_.empty() ? 0 : data_.size() / columns_.size(); }
  const std::vector<std::string>& columns() const { return columns_; }
  double at(std::size_t row, std::size_t col) const { return data_[row * columns_.size() + col]; }
  /// Row `row`'s values, in column order.
  std::span<const double> Row(std::size_t row) const {
    return {data_.data() + row * columns_.size(), columns_.size()};
  }

  /// Full-precision (17 significant digits) text of the table.
  std::string ToString() const;
  void Save(const std::filesystem::path& path) const { WriteFileAtomic(path, ToString()); }

 private:
  std::vector<std::string> columns_;
  std::vector<double> data_;
};

/// A parsed numeric CSV file with a header row. Strict: a missing column, a non-numeric or NaN
/// cell, or a row of the wrong width is an InputError naming the file and line.
struct CsvData {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> cells;  ///< raw cells, row-major
  std::vector<int> line_numbers;                ///< 1-based source line of each row
  std::vector<std::string> comments;  ///< '#' lines, in order, without the '#' and one space

  /// Index of `column`; throws InputError naming `source` when absent.
  std::size_t Column(const std::string& column, const std::string& source) const;
};

/// Parses CSV text: comma separated, RFC 4180 quoting on a line (a cell in double quotes keeps
/// its commas; "" in it is a quote), '#' comment lines and blank lines skipped.
CsvData ParseCsv(const std::string& text, const std::string& source);

/// The machine's physical memory [bytes] (0 when unknown): what a mesh's matrices are checked
/// against before they are allocated.
double PhysicalMemoryBytes();

}  // namespace efish
