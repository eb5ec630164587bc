#include "efish/core/io.h"

#include <gtest/gtest.h>

#include <filesystem>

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
