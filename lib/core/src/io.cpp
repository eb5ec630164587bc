#include "efish/core/io.h"

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include <unistd.h>

#include "efish/core/error.h"

namespace efish {

void WriteFileAtomic(const std::filesystem::path& path, const std::string& contents) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw InputError(path.string() + ": is a folder: name the file to write");
  if (path.has_parent_path()) {
    fs::create_directories(path.parent_path(), ec);
    if (ec)
      throw InputError(path.parent_path().string() + ": cannot create folder: " + ec.message());
  }
  fs::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path.string() + ": cannot open for writing");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) {
      out.close();
      fs::remove(tmp, ec);
      throw InputError(path.string() + ": write failed");
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(path.string() + ": cannot move the finished file into place: " + ec.message());
  }
}

void PrepareOutputFolder(const std::filesystem::path& out,
                         std::initializer_list<const char*> owned) {
  if (out.empty())
    throw InputError("the output folder is an empty path (--out \"\"): name a folder");
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec || !std::filesystem::is_directory(out))
    throw InputError(out.string() + ": cannot create the output folder" +
                     (ec ? ": " + ec.message() : std::string(": a file is in the way")));
  WriteFileAtomic(out / ".efish_write_test", "");  // throws InputError naming the path
  std::filesystem::remove(out / ".efish_write_test", ec);
  for (const char* f : owned) std::filesystem::remove(out / f, ec);
}

std::string ReadTextFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw InputError(path.string() +
                     ": not a regular file (a folder or a device cannot be read as text)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open file (does it exist?)");
  std::ostringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);  // a byte-order mark
  RequireUtf8(text, path.string());
  return text;
}

namespace {
// Length of the well-formed UTF-8 sequence at text[i], 0 when there is none (RFC 3629 table 2).
std::size_t Utf8Length(std::string_view text, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(text[i + k]); };
  const std::size_t left = text.size() - i;
  const unsigned c = b(0);
  if (c < 0x80) return 1;
  auto cont = [&](std::size_t k, unsigned lo = 0x80, unsigned hi = 0xBF) {
    return k < left && b(k) >= lo && b(k) <= hi;
  };
  if (c >= 0xC2 && c <= 0xDF) return cont(1) ? 2 : 0;
  if (c == 0xE0) return cont(1, 0xA0) && cont(2) ? 3 : 0;
  if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) return cont(1) && cont(2) ? 3 : 0;
  if (c == 0xED) return cont(1, 0x80, 0x9F) && cont(2) ? 3 : 0;  // no surrogates
  if (c == 0xF0) return cont(1, 0x90) && cont(2) && cont(3) ? 4 : 0;
  if (c >= 0xF1 && c <= 0xF3) return cont(1) && cont(2) && cont(3) ? 4 : 0;
  if (c == 0xF4) return cont(1, 0x80, 0x8F) && cont(2) && cont(3) ? 4 : 0;
  return 0;
}
}  // namespace

std::optional<Utf8Problem> FindNonUtf8(std::string_view text) {
  std::size_t line = 1, line_start = 0;
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = Utf8Length(text, i);
    if (n == 0) {
      char byte[8];
      std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned char>(text[i]));
      const std::size_t column = i - line_start + 1;
      return Utf8Problem{line, column,
                         std::string("byte ") + byte + " at column " + std::to_string(column)};
    }
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
    i += n;
  }
  return std::nullopt;
}

void RequireUtf8(std::string_view text, const std::string& source) {
  if (const auto p = FindNonUtf8(text))
    throw InputError(source + ":" + std::to_string(p->line) + ": not UTF-8 text (" + p->what +
                     "; a Latin-1 or Windows-1252 file? save it as UTF-8)");
}

void WriteJson(const std::filesystem::path& path, const nlohmann::json& json) {
  WriteFileAtomic(path, json.dump(2) + "\n");
}

CsvTable::CsvTable(std::vector<std::string> columns) : columns_(std::move(columns)) {
  std::set<std::string> seen;
  for (const auto& c : columns_) {
    if (c.empty() || c.find(',') != std::string::npos) {
      throw InternalError("CsvTable: empty column name or name with a comma: '" + c + "'");
    }
    if (!seen.insert(c).second) throw InternalError("CsvTable: duplicate column '" + c + "'");
  }
}

void CsvTable::AddRow(const std::vector<double>& row) {
  if (row.size() != columns_.size()) {
    throw InternalError("CsvTable::AddRow: " + std::to_string(row.size()) + " values for " +
                        std::to_string(columns_.size()) + " columns");
  }
  data_.insert(data_.end(), row.begin(), row.end());
}

std::string CsvTable::ToString() const {
  std::string s;
  for (std::size_t c = 0; c < columns_.size(); ++c) s += (c ? "," : "") + columns_[c];
  s += '\n';
  char buf[32];
  for (std::size_t r = 0; r < rows(); ++r) {
    for (std::size_t c = 0; c < columns_.size(); ++c) {
      std::snprintf(buf, sizeof buf, "%.17g", at(r, c));
      if (c) s += ',';
      s += buf;
    }
    s += '\n';
  }
  return s;
}

std::size_t CsvData::Column(const std::string& column, const std::string& source) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == column) return i;
  }
  throw InputError(source + ": missing column '" + column + "'");
}

namespace {
// One line's cells, with RFC 4180 quoting: a cell in double quotes keeps its commas and spaces,
// and "" inside it is one quote. Unquoted cells are trimmed of spaces and tabs. A quote left
// open at the end of the line, or text after a closing quote, is an InputError at `where`.
std::vector<std::string> SplitCells(const std::string& line, const std::string& where) {
  std::vector<std::string> out;
  std::size_t i = 0;
  const std::size_t n = line.size();
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (true) {
    while (i < n && blank(line[i])) ++i;
    std::string cell;
    if (i < n && line[i] == '"') {
      ++i;
      bool closed = false;
      while (i < n) {
        if (line[i] == '"') {
          if (i + 1 < n && line[i + 1] == '"') {
            cell += '"';
            i += 2;
            continue;
          }
          closed = true;
          ++i;
          break;
        }
        cell += line[i++];
      }
      if (!closed)
        throw InputError(where + ": a quoted cell is not closed on its line (cells " +
                         std::to_string(out.size() + 1) + " on)");
      while (i < n && blank(line[i])) ++i;
      if (i < n && line[i] != ',')
        throw InputError(where + ": cell " + std::to_string(out.size() + 1) +
                         ": text after its closing quote");
    } else {
      const std::size_t start = i;
      while (i < n && line[i] != ',') ++i;
      cell = line.substr(start, i - start);
      while (!cell.empty() && blank(cell.back())) cell.pop_back();
    }
    out.push_back(std::move(cell));
    if (i >= n) break;
    ++i;  // the comma
  }
  return out;
}
}  // namespace

CsvData ParseCsv(const std::string& text, const std::string& source) {
  CsvData data;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    if (line[first] == '#') {
      const std::size_t from = first + 1 + (line.compare(first, 2, "# ") == 0 ? 1 : 0);
      data.comments.push_back(line.substr(from));
      continue;
    }
    auto cells = SplitCells(line, source + ":" + std::to_string(number));
    if (!header) {
      std::set<std::string> seen;
      for (const auto& c : cells) {
        if (c.empty())
          throw InputError(source + ":" + std::to_string(number) + ": empty column name");
        if (!seen.insert(c).second) {
          throw InputError(source + ":" + std::to_string(number) + ": duplicate column '" + c +
                           "'");
        }
      }
      data.columns = std::move(cells);
      header = true;
      continue;
    }
    if (cells.size() != data.columns.size()) {
      throw InputError(source + ":" + std::to_string(number) + ": expected " +
                       std::to_string(data.columns.size()) + " cells, got " +
                       std::to_string(cells.size()));
    }
    data.cells.push_back(std::move(cells));
    data.line_numbers.push_back(number);
  }
  if (!header) throw InputError(source + ": no header row (the file is empty)");
  return data;
}

double PhysicalMemoryBytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

}  // namespace efish
