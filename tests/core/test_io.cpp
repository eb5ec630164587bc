#include "efish/core/io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "efish/core/error.h"

namespace efish {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("efish_test_" + name + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

TEST(Io, CsvRoundTripWithFullPrecision) {
  CsvTable t({"t_s", "I1_A"});
  t.AddRow({0.1, 1.0 / 3.0});
  t.AddRow({0.2, -2.5e-7});
  const fs::path dir = TempDir("csv");
  t.Save(dir / "sub" / "a.csv");
  const CsvData d = ParseCsv(ReadTextFile(dir / "sub" / "a.csv"), "a.csv");
  ASSERT_EQ(d.columns, (std::vector<std::string>{"t_s", "I1_A"}));
  ASSERT_EQ(d.cells.size(), 2u);
  EXPECT_EQ(std::stod(d.cells[0][1]), 1.0 / 3.0);
  EXPECT_EQ(d.line_numbers[1], 3);
  EXPECT_FALSE(fs::exists(dir / "sub" / "a.csv.tmp"));
  fs::remove_all(dir);
}

TEST(Io, CsvRejectsWrongRowWidthAndDuplicates) {
  CsvTable t({"a", "b"});
  EXPECT_THROW(t.AddRow({1.0}), InternalError);
  EXPECT_THROW(CsvTable({"a", "a"}), InternalError);
  try {
    ParseCsv("a,b\n1,2\n3\n", "data.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "data.csv:3: expected 2 cells, got 1");
  }
  EXPECT_THROW(ParseCsv("a,a\n", "d.csv"), InputError);
  EXPECT_THROW(ParseCsv("# only a comment\n", "d.csv"), InputError);
  const CsvData d = ParseCsv("a,b\n1,2\n", "d.csv");
  try {
    d.Column("c", "d.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "d.csv: missing column 'c'");
  }
}

// Text that is not UTF-8 is refused where it is read, naming the line and column: Latin-1 names
// otherwise reached the JSON outputs and failed there (exit 3), after the whole run.
TEST(Io, TextThatIsNotUtf8IsRefusedNamingItsLine) {
  EXPECT_FALSE(FindNonUtf8("plain\ncaf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x90\x9F"));  // é € 🐟
  const auto at = [](std::string_view text) {
    const auto p = FindNonUtf8(text);
    return p ? std::to_string(p->line) + ":" + std::to_string(p->column) : std::string("ok");
  };
  EXPECT_EQ(at("name: caf\xE9\n"), "1:10");  // Latin-1 é
  EXPECT_EQ(at("a\nb\n\xC0\x80"), "3:1");    // an overlong NUL
  EXPECT_EQ(at("x \xED\xA0\x80"), "1:3");    // a UTF-16 surrogate
  EXPECT_EQ(at("\xF4\x90\x80\x80"), "1:1");  // above U+10FFFF
  EXPECT_EQ(at("ok \xE2\x82"), "1:4");       // cut short at the end
  EXPECT_EQ(at("\x80"), "1:1");              // a lone continuation byte
  const fs::path d = TempDir("utf8");
  fs::create_directories(d);
  std::ofstream(d / "latin1.yaml") << "schema_version: 1\nname: caf\xE9\n";
  try {
    ReadTextFile(d / "latin1.yaml");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("latin1.yaml:2: not UTF-8 text (byte 0xE9 at column 10"),
              std::string::npos)
        << e.what();
  }
}

// A UTF-8 byte-order mark (spreadsheets write one) is dropped: the first column keeps its name.
TEST(Io, AByteOrderMarkIsDropped) {
  const fs::path d = TempDir("bom");
  fs::create_directories(d);
  std::ofstream(d / "a.csv") << "\xEF\xBB\xBFt_s,x_m\n0,1\n";
  const CsvData c = ParseCsv(ReadTextFile(d / "a.csv"), "a.csv");
  EXPECT_EQ(c.columns.front(), "t_s");
  EXPECT_EQ(c.Column("t_s", "a.csv"), 0u);
}

TEST(Io, MissingFileIsAnInputError) {
  EXPECT_THROW(ReadTextFile("/nonexistent/efish.yaml"), InputError);
}

TEST(Io, FailedWriteLeavesNoFile) {
  // A folder cannot be replaced by a file: the write fails and leaves the folder as it was.
  const fs::path dir = TempDir("atomic");
  fs::create_directories(dir / "target");
  EXPECT_THROW(WriteFileAtomic(dir / "target", "x"), InputError);
  EXPECT_TRUE(fs::is_directory(dir / "target"));
  EXPECT_FALSE(fs::exists(dir / "target.tmp"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace efish
