// io/text_table.h: whitespace tables with '#' comments; every problem is a
// ReadError "path:line: ..." naming the file and the 1-based line.

#include "io/text_table.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/read_error.h"
#include "io_test_util.h"

namespace uniat::io {
namespace {

using uniat::testing::ReadErrorAt;
using uniat::testing::ScopedTempDir;
using uniat::testing::WriteTextFile;

TEST(ReadTable, SkipsCommentsAndBlankLinesAndKeepsLineNumbers) {
  ScopedTempDir dir;
  const std::string path = dir.File("table.txt");
  WriteTextFile(path,
                "# header comment\n"          // 1
                "\n"                          // 2
                "a 1 2   3\n"                 // 3
                "   \t  \n"                   // 4: whitespace only
                "b\t4 5 # trailing comment\n"  // 5
                "   # indented comment\n"     // 6
                "c 6#glued comment\n"         // 7
                "d 7");                       // 8: no final newline
  const std::vector<TableRow> rows = ReadTable(path);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].line, 3);
  EXPECT_EQ(rows[0].fields, (std::vector<std::string>{"a", "1", "2", "3"}));
  EXPECT_EQ(rows[1].line, 5);
  EXPECT_EQ(rows[1].fields, (std::vector<std::string>{"b", "4", "5"}));
  EXPECT_EQ(rows[2].line, 7);
  EXPECT_EQ(rows[2].fields, (std::vector<std::string>{"c", "6"}));
  EXPECT_EQ(rows[3].line, 8);
  EXPECT_EQ(rows[3].fields, (std::vector<std::string>{"d", "7"}));
}

TEST(ReadTable, CrLfLineEndingsAreWhitespace) {
  ScopedTempDir dir;
  const std::string path = dir.File("crlf.txt");
  WriteTextFile(path, "# c\r\na 1\r\n\r\nb 2\r\n");
  const std::vector<TableRow> rows = ReadTable(path);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].line, 2);
  EXPECT_EQ(rows[0].fields, (std::vector<std::string>{"a", "1"}));
  EXPECT_EQ(rows[1].line, 4);
  EXPECT_EQ(rows[1].fields, (std::vector<std::string>{"b", "2"}));
}

TEST(ReadTable, EmptyAndCommentOnlyFilesHaveNoRows) {
  ScopedTempDir dir;
  WriteTextFile(dir.File("empty.txt"), "");
  WriteTextFile(dir.File("comments.txt"), "# a\n#b\n\n");
  EXPECT_TRUE(ReadTable(dir.File("empty.txt")).empty());
  EXPECT_TRUE(ReadTable(dir.File("comments.txt")).empty());
}

TEST(ReadTable, MissingFileIsAReadErrorOfTheWholeFile) {
  ScopedTempDir dir;
  const std::string path = dir.File("no_such_table.txt");
  EXPECT_TRUE(ReadErrorAt([&] { ReadTable(path); }, path, 0, "cannot open the file"));
}

TableRow Row(int line, std::vector<std::string> fields) {
  TableRow row;
  row.line = line;
  row.fields = std::move(fields);
  return row;
}

// std::ifstream opens a folder on Linux and reads nothing: the table
// would read as empty ("the observation table has no observations").
TEST(ReadTable, AFolderIsAReadErrorOfTheWholeFile) {
  ScopedTempDir dir;
  EXPECT_TRUE(ReadErrorAt([&] { ReadTable(dir.path()); }, dir.path(), 0, "is a folder, not a file"));
}

TEST(ParseNumber, ReadsFiniteNumbers) {
  const TableRow row = Row(7, {"id", "12.5", "-3e2", "+4", "1e-300", "-0", "500000.125"});
  EXPECT_EQ(ParseNumber("f.txt", row, 1, "X"), 12.5);
  EXPECT_EQ(ParseNumber("f.txt", row, 2, "Y"), -300.0);
  EXPECT_EQ(ParseNumber("f.txt", row, 3, "W"), 4.0);
  EXPECT_EQ(ParseNumber("f.txt", row, 4, "V"), 1e-300);  // small but normal
  EXPECT_EQ(ParseNumber("f.txt", row, 5, "U"), 0.0);
  EXPECT_EQ(ParseNumber("f.txt", row, 6, "T"), 500000.125);
}

TEST(ParseNumber, SubnormalNumbersAreFinite) {
  // strtod sets ERANGE for a subnormal result (glibc); the value is still a
  // finite number and must not be reported as "not finite".
  const TableRow row = Row(2, {"P1", "1e-310"});
  double v = -1.0;
  EXPECT_NO_THROW(v = ParseNumber("f.txt", row, 1, "X"));
  EXPECT_EQ(v, 1e-310);
}

TEST(ParseNumber, NonNumbersNameFileLineAndColumn) {
  const TableRow row = Row(12, {"P1", "abc", "1.5x", "", "1,5", "--1"});
  EXPECT_TRUE(ReadErrorAt([&] { ParseNumber("pts.txt", row, 1, "X"); }, "pts.txt", 12,
                          "column 'X': 'abc' is not a number"));
  EXPECT_TRUE(ReadErrorAt([&] { ParseNumber("pts.txt", row, 2, "Y"); }, "pts.txt", 12,
                          "column 'Y': '1.5x' is not a number"));
  EXPECT_TRUE(ReadErrorAt([&] { ParseNumber("pts.txt", row, 3, "Z"); }, "pts.txt", 12,
                          "column 'Z': '' is not a number"));
  EXPECT_TRUE(ReadErrorAt([&] { ParseNumber("pts.txt", row, 4, "Z"); }, "pts.txt", 12,
                          "'1,5' is not a number"));
  EXPECT_TRUE(ReadErrorAt([&] { ParseNumber("pts.txt", row, 5, "Z"); }, "pts.txt", 12,
                          "'--1' is not a number"));
}

TEST(ParseNumber, NanAndInfinityAreRejected) {
  const TableRow row = Row(3, {"P1", "nan", "inf", "-Infinity", "NAN(0x1)", "1e999", "-1e400"});
  const char* texts[] = {"nan", "inf", "-Infinity", "NAN(0x1)", "1e999", "-1e400"};
  for (int f = 1; f <= 6; ++f) {
    EXPECT_TRUE(ReadErrorAt([&] { ParseNumber("p.txt", row, f, "Y"); }, "p.txt", 3,
                            std::string("column 'Y': '") + texts[f - 1] + "' is not finite"))
        << texts[f - 1];
  }
}

TEST(ParseNumber, MissingColumnNamesIt) {
  const TableRow row = Row(9, {"P1", "1", "2"});
  EXPECT_TRUE(ReadErrorAt([&] { ParseNumber("p.txt", row, 3, "Z"); }, "p.txt", 9,
                          "missing column 'Z'"));
  EXPECT_TRUE(ReadErrorAt([&] { ParseNumber("p.txt", row, 10, "kappa"); }, "p.txt", 9,
                          "missing column 'kappa'"));
}

TEST(ReadPointTable, ReadsIdsAndCoordinatesIgnoringExtraColumns) {
  ScopedTempDir dir;
  const std::string path = dir.File("points.txt");
  WriteTextFile(path,
                "# id X Y Z\n"
                "P1 1.5 -2 3e2\n"
                "\n"
                "17 500000.125 5400000.25 99.5 extra columns 1 2\n");
  const std::vector<adjust::ObjectPoint> points = ReadPointTable(path);
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].id, "P1");
  EXPECT_EQ(points[0].Xbar, Eigen::Vector3d(1.5, -2.0, 300.0));  // exact: the text is exact
  EXPECT_EQ(points[1].id, "17");
  EXPECT_EQ(points[1].Xbar, Eigen::Vector3d(500000.125, 5400000.25, 99.5));
}

TEST(ReadPointTable, RejectsDuplicateIdsAtTheSecondOccurrence) {
  ScopedTempDir dir;
  const std::string path = dir.File("dup.txt");
  WriteTextFile(path, "A 1 2 3\nB 1 2 3\n# comment\nA 4 5 6\n");
  EXPECT_TRUE(ReadErrorAt([&] { ReadPointTable(path); }, path, 4, "duplicate point id 'A'"));
}

TEST(ReadPointTable, RejectsShortRows) {
  ScopedTempDir dir;
  const std::string path = dir.File("short.txt");
  WriteTextFile(path, "A 1 2 3\n\nB 1 2 # Z is missing\n");
  EXPECT_TRUE(
      ReadErrorAt([&] { ReadPointTable(path); }, path, 3, "expected 'id X Y Z', got 3 field(s)"));
  WriteTextFile(path, "A\n");
  EXPECT_TRUE(
      ReadErrorAt([&] { ReadPointTable(path); }, path, 1, "expected 'id X Y Z', got 1 field(s)"));
}

TEST(ReadPointTable, RejectsNanAndInfinity) {
  ScopedTempDir dir;
  const std::string path = dir.File("nan.txt");
  WriteTextFile(path, "A 1 2 3\nB 1 nan 3\n");
  EXPECT_TRUE(
      ReadErrorAt([&] { ReadPointTable(path); }, path, 2, "column 'Y': 'nan' is not finite"));
  WriteTextFile(path, "# x\nA 1 2 3\nB 1 2 -inf\n");
  EXPECT_TRUE(
      ReadErrorAt([&] { ReadPointTable(path); }, path, 3, "column 'Z': '-inf' is not finite"));
  WriteTextFile(path, "A 1e400 2 3\n");
  EXPECT_TRUE(ReadErrorAt([&] { ReadPointTable(path); }, path, 1, "column 'X'"));
  WriteTextFile(path, "A one 2 3\n");
  EXPECT_TRUE(
      ReadErrorAt([&] { ReadPointTable(path); }, path, 1, "column 'X': 'one' is not a number"));
}

TEST(ReadPointTable, MissingFile) {
  ScopedTempDir dir;
  const std::string path = dir.File("none.txt");
  EXPECT_TRUE(ReadErrorAt([&] { ReadPointTable(path); }, path, 0, "cannot open the file"));
}

TEST(ReadError, FormatsPathLineMessage) {
  EXPECT_STREQ(ReadError("a/b.txt", 42, "expected 'id X Y Z'").what(),
               "a/b.txt:42: expected 'id X Y Z'");
  EXPECT_STREQ(ReadError("a/b.txt", 0, "cannot open the file").what(),
               "a/b.txt: cannot open the file");
  const ReadError e("x", 3, "m");
  EXPECT_EQ(e.path(), "x");
  EXPECT_EQ(e.line(), 3);
}

}  // namespace
}  // namespace uniat::io
