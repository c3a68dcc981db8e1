// io/json_document.h: a JSON file that remembers the line of every value, so
// that errors about its content read "path:line: message".

#include "io/json_document.h"

#include <string>

#include <gtest/gtest.h>

#include "io/read_error.h"
#include "io_test_util.h"

namespace uniat::io {
namespace {

using uniat::testing::LineContaining;
using uniat::testing::ReadErrorAt;
using uniat::testing::ScopedTempDir;
using uniat::testing::WriteTextFile;

// Each value's line is found by LineContaining on a unique marker.
const char* const kNested = R"({
  "name": "block",
  "cameras": [
    {
      "id": "dmc",
      "params": {
        "c": 100.5,
        "xp_H": 0.01
      },
      "extent": [-1, -2,
                 3, 4]
    },
    {"id": "second", "params": {"c": 50}}
  ],
  "with/slash": 1,
  "with~tilde": {"inner": true},
  "quoted \"key\"": "value with } and ] and , inside",
  "late":
      [
        [10, 20],
        [30,
         40]
      ],
  "empty_object": {},
  "empty_array": []
})";

TEST(JsonDocument, LineOfNestedPointers) {
  const std::string text = kNested;
  const JsonDocument doc = JsonDocument::Parse(text, "nested.json");
  EXPECT_EQ(doc.path(), "nested.json");
  EXPECT_EQ(doc.root()["cameras"][0]["params"]["c"].get<double>(), 100.5);

  EXPECT_EQ(doc.LineOf(""), 1);  // the root object
  EXPECT_EQ(doc.LineOf("/name"), LineContaining(text, "\"name\""));
  EXPECT_EQ(doc.LineOf("/cameras"), LineContaining(text, "\"cameras\""));
  EXPECT_EQ(doc.LineOf("/cameras/0"), LineContaining(text, "    {"));
  EXPECT_EQ(doc.LineOf("/cameras/0/id"), LineContaining(text, "\"dmc\""));
  EXPECT_EQ(doc.LineOf("/cameras/0/params"), LineContaining(text, "\"params\""));
  EXPECT_EQ(doc.LineOf("/cameras/0/params/c"), LineContaining(text, "\"c\": 100.5"));
  EXPECT_EQ(doc.LineOf("/cameras/0/params/xp_H"), LineContaining(text, "\"xp_H\""));
  EXPECT_EQ(doc.LineOf("/cameras/0/extent"), LineContaining(text, "\"extent\""));
  EXPECT_EQ(doc.LineOf("/cameras/0/extent/0"), LineContaining(text, "\"extent\""));
  EXPECT_EQ(doc.LineOf("/cameras/0/extent/2"), LineContaining(text, "3, 4]"));
  EXPECT_EQ(doc.LineOf("/cameras/1"), LineContaining(text, "\"second\""));
  EXPECT_EQ(doc.LineOf("/cameras/1/params/c"), LineContaining(text, "\"second\""));
  // JSON pointer escapes: '/' -> ~1, '~' -> ~0 (RFC 6901).
  EXPECT_EQ(doc.LineOf("/with~1slash"), LineContaining(text, "\"with/slash\""));
  EXPECT_EQ(doc.LineOf("/with~0tilde/inner"), LineContaining(text, "\"with~tilde\""));
  // Brackets, braces and commas inside strings do not disturb the scanner.
  EXPECT_EQ(doc.LineOf("/quoted \"key\""), LineContaining(text, "quoted"));
  // A value starting on a line after its key belongs to the key's line; its
  // elements keep their own lines.
  EXPECT_EQ(doc.LineOf("/late"), LineContaining(text, "\"late\""));
  EXPECT_EQ(doc.LineOf("/late/0"), LineContaining(text, "[10, 20]"));
  EXPECT_EQ(doc.LineOf("/late/0/1"), LineContaining(text, "[10, 20]"));
  EXPECT_EQ(doc.LineOf("/late/1/1"), LineContaining(text, "40]"));
  EXPECT_EQ(doc.LineOf("/empty_object"), LineContaining(text, "\"empty_object\""));
  EXPECT_EQ(doc.LineOf("/empty_array"), LineContaining(text, "\"empty_array\""));
}

TEST(JsonDocument, LineOfAMissingValueIsItsNearestEnclosingValue) {
  const std::string text = kNested;
  const JsonDocument doc = JsonDocument::Parse(text, "nested.json");
  EXPECT_EQ(doc.LineOf("/cameras/0/params/k1"), LineContaining(text, "\"params\""));
  EXPECT_EQ(doc.LineOf("/cameras/0/params/k1/deeper"), LineContaining(text, "\"params\""));
  EXPECT_EQ(doc.LineOf("/cameras/7"), LineContaining(text, "\"cameras\""));
  EXPECT_EQ(doc.LineOf("/nothing"), 1);
}

TEST(JsonDocument, LinesCountFromTheFirstLineEvenAfterLeadingBlankLines) {
  const std::string text = "\n\n  {\n  \"a\": {\n    \"b\": [1,\n 2]\n  }\n}\n";
  const JsonDocument doc = JsonDocument::Parse(text, "x.json");
  EXPECT_EQ(doc.LineOf(""), 3);
  EXPECT_EQ(doc.LineOf("/a"), 4);
  EXPECT_EQ(doc.LineOf("/a/b"), 5);
  EXPECT_EQ(doc.LineOf("/a/b/1"), 6);
}

TEST(JsonDocument, LineOfAKeyWithAUnicodeEscape) {
  // nlohmann decodes "\u00e9" to "é"; the line index must use the same key.
  const std::string text = "{\n\"x\": 1,\n\"caf\\u00e9\": 2\n}";
  const JsonDocument doc = JsonDocument::Parse(text, "u.json");
  ASSERT_TRUE(doc.root().contains("caf\xc3\xa9"));
  EXPECT_EQ(doc.LineOf("/caf\xc3\xa9"), 3);
}

TEST(JsonDocument, SyntaxErrorsReportTheirLine) {
  struct Case {
    const char* text;
    int line;
  };
  const Case cases[] = {
      {"{\n \"a\": 1,\n \"b\": 2\n \"c\": 3\n}", 4},  // missing comma before "c"
      {"{\n \"a\": [1,\n 2,,\n 3]}", 3},              // double comma
      {"{\n \"a\": 1,\n \"b\": NaN\n}", 3},           // JSON has no NaN
      {"{\n\"a\": 1}\n\n  trailing", 4},              // garbage after the value
      {"{\n \"a\": \"open string\n}", 2},             // newline inside a string
      {"", 1},                                        // empty file
  };
  for (const Case& c : cases) {
    EXPECT_TRUE(ReadErrorAt([&] { JsonDocument::Parse(c.text, "bad.json"); }, "bad.json", c.line,
                            "malformed JSON: "))
        << c.text;
  }
}

TEST(JsonDocument, SyntaxErrorMessageIsNlohmannsReasonWithoutItsPrefix) {
  try {
    JsonDocument::Parse("{\n \"a\": 1,\n \"b\": 2\n \"c\": 3\n}", "bad.json");
    FAIL() << "no error";
  } catch (const ReadError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find("[json.exception"), std::string::npos) << what;
    EXPECT_NE(what.find("expected '}'"), std::string::npos) << what;
  }
}

TEST(JsonDocument, NumberOverflowIsAReadErrorWithItsLine) {
  // nlohmann throws out_of_range.406 (not parse_error) for 1e999; a reader
  // must still answer "path:line: ...".
  EXPECT_TRUE(ReadErrorAt([] { JsonDocument::Parse("{\n \"c\": 1e999\n}", "big.json"); },
                          "big.json", 2, "1e999"));
}

TEST(JsonDocument, FailFormatsPathLineMessage) {
  const std::string text = kNested;
  const JsonDocument doc = JsonDocument::Parse(text, "dir/p.json");
  const int line = LineContaining(text, "\"c\": 100.5");
  EXPECT_TRUE(ReadErrorAt([&] { doc.Fail("/cameras/0/params/c", "'c' must be > 0"); },
                          "dir/p.json", line, "'c' must be > 0"));
  try {
    doc.Fail("/cameras/0/params/c", "'c' must be > 0");
  } catch (const ReadError& e) {
    EXPECT_EQ(std::string(e.what()), "dir/p.json:" + std::to_string(line) + ": 'c' must be > 0");
  }
  // The root is line 1.
  EXPECT_TRUE(ReadErrorAt([&] { doc.Fail("", "whole file"); }, "dir/p.json", 1, "whole file"));
}

TEST(JsonDocument, ReadReadsAFileAndNamesItInErrors) {
  ScopedTempDir dir;
  const std::string good = dir.File("good.json");
  WriteTextFile(good, "{\n  \"x\": [1, 2]\n}\n");
  const JsonDocument doc = JsonDocument::Read(good);
  EXPECT_EQ(doc.path(), good);
  EXPECT_EQ(doc.root()["x"][1].get<int>(), 2);
  EXPECT_EQ(doc.LineOf("/x/1"), 2);

  const std::string bad = dir.File("bad.json");
  WriteTextFile(bad, "{\n  \"x\": [1, 2\n}\n");
  EXPECT_TRUE(ReadErrorAt([&] { JsonDocument::Read(bad); }, bad, 3, "malformed JSON"));

  const std::string missing = dir.File("missing.json");
  EXPECT_TRUE(
      ReadErrorAt([&] { JsonDocument::Read(missing); }, missing, 0, "cannot open the file"));
}

// Issue 11: 50 000 nested '[' in a project's "description" crashed the
// recursive line indexer (and took memory quadratic in the depth). Nesting
// deeper than kMaxDepth is refused at the line where it goes too deep, while
// nlohmann parses (the document is never built that deep).
TEST(JsonDocument, NestingDeeperThanTheLimitIsRefusedAtItsLine) {
  const std::string deep(50000, '[');
  const std::string text = "{\n  \"uniat_project\": 1,\n  \"description\":\n" + deep + "\n}\n";
  EXPECT_TRUE(ReadErrorAt([&] { JsonDocument::Parse(text, "deep.json"); }, "deep.json", 4,
                          "nesting deeper than 256"));
  // The same when the brackets are closed (valid JSON), and one bracket a line.
  std::string closed = "{\"d\":\n";
  for (int i = 0; i < 300; ++i) closed += "[\n";
  for (int i = 0; i < 300; ++i) closed += "]";
  closed += "}";
  // The root object is level 1, so the 256th '[' (line 1 + 256) is level 257.
  EXPECT_TRUE(ReadErrorAt([&] { JsonDocument::Parse(closed, "deep.json"); }, "deep.json", 257,
                          "nesting deeper than 256"));
}

TEST(JsonDocument, NestingUpToTheLimitIsAccepted) {
  const int n = JsonDocument::kMaxDepth;
  const std::string text = std::string(n, '[') + "7" + std::string(n, ']');
  const JsonDocument doc = JsonDocument::Parse(text, "ok.json");
  std::string pointer;
  for (int i = 1; i < n; ++i) pointer += "/0";
  EXPECT_EQ(doc.LineOf(pointer + "/0"), 1);
  const nlohmann::json* v = &doc.root();
  for (int i = 0; i < n; ++i) v = &(*v)[0];
  EXPECT_EQ(v->get<int>(), 7);
  EXPECT_TRUE(ReadErrorAt([&] { JsonDocument::Parse("[" + text + "]", "x.json"); }, "x.json", 1,
                          "nesting deeper than 256"));
}

TEST(JsonDocument, BracketsInsideStringsDoNotCountAsNesting) {
  const std::string text = "{\n\"s\": \"" + std::string(1000, '[') + "\\\"" +
                           std::string(1000, '{') + "\",\n\"t\": 2\n}";
  const JsonDocument doc = JsonDocument::Parse(text, "s.json");
  EXPECT_EQ(doc.root()["s"].get<std::string>().size(), 2001u);
  EXPECT_EQ(doc.LineOf("/t"), 3);
}

// The old index stored every value's full JSON pointer: a long key over a
// long array cost key length × elements (here 2e10 bytes). The node index
// stores each key once.
TEST(JsonDocument, LineIndexIsLinearInTheFileSize) {
  const std::string key(200000, 'k');
  std::string text = "{\"" + key + "\": [\n";
  for (int i = 0; i < 100000; ++i) text += i == 0 ? "1" : ",1";
  text += "\n, 2]}";
  const JsonDocument doc = JsonDocument::Parse(text, "wide.json");
  EXPECT_EQ(doc.LineOf("/" + key), 1);
  EXPECT_EQ(doc.LineOf("/" + key + "/99999"), 2);
  EXPECT_EQ(doc.LineOf("/" + key + "/100000"), 3);
  EXPECT_EQ(doc.LineOf("/" + key + "/100001"), 1);  // no such element: the array
}

TEST(JsonDocument, LineOfADuplicateKeyIsTheLastOneAsTheDocumentKeepsIt) {
  const std::string text = "{\n\"a\": 1,\n\"b\": 2,\n\"a\": 3\n}";
  const JsonDocument doc = JsonDocument::Parse(text, "dup.json");
  EXPECT_EQ(doc.root()["a"].get<int>(), 3);
  EXPECT_EQ(doc.LineOf("/a"), 4);
  EXPECT_EQ(doc.LineOf("/b"), 3);
}

TEST(JsonDocument, ArrayIndicesAreCanonicalDecimals) {
  const std::string text = "{\"x\":\n[10,\n20]}";
  const JsonDocument doc = JsonDocument::Parse(text, "i.json");
  EXPECT_EQ(doc.LineOf("/x/1"), 3);
  EXPECT_EQ(doc.LineOf("/x/01"), 1);  // not an index: the array's line
  EXPECT_EQ(doc.LineOf("/x/-1"), 1);
  EXPECT_EQ(doc.LineOf("/x/99999999999999999999"), 1);
}

TEST(JsonDocument, ReadRefusesAFolder) {
  ScopedTempDir dir;
  EXPECT_TRUE(ReadErrorAt([&] { JsonDocument::Read(dir.path()); }, dir.path(), 0,
                          "is a folder, not a file"));
}

}  // namespace
}  // namespace uniat::io
