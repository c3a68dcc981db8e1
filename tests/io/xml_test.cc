// The metadata XML reader: text, children, lines, CDATA, attributes and
// comments skipped; malformed input refused at its line; nesting bounded.
#include "io/xml.h"

#include <string>

#include <gtest/gtest.h>

#include "io/read_error.h"

namespace uniat::io {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseXml(text, "m.xml");
  } catch (const ReadError& e) {
    return e.what();
  }
  return "";
}

TEST(ParseXml, ElementsTextAndLines) {
  const std::string text =
      "<?xml version=\"1.0\"?>\n<!-- a comment -->\n<isd a=\"x>y\">\n  <IMD>\n"
      "    <N>3</N><N> 4 </N>\n    <C><![CDATA[<raw>]]></C>\n  </IMD>\n  <E/>\n</isd>\n";
  const auto root = ParseXml(text, "m.xml");
  EXPECT_EQ(root->name, "isd");
  EXPECT_EQ(root->line, 3);
  const XmlElement* imd = root->Child("IMD");
  ASSERT_NE(imd, nullptr);
  EXPECT_EQ(imd->line, 4);
  EXPECT_EQ(imd->parent, root.get());
  const auto n = imd->All("N");
  ASSERT_EQ(n.size(), 2u);
  EXPECT_EQ(n[0]->text, "3");
  EXPECT_EQ(n[1]->text, " 4 ");
  EXPECT_EQ(n[1]->line, 5);
  EXPECT_EQ(root->Descendant("C")->text, "<raw>");
  EXPECT_NE(root->Child("E"), nullptr);
  EXPECT_EQ(root->Child("missing"), nullptr);
}

TEST(ParseXml, MalformedInputNamesTheLine) {
  EXPECT_EQ(ErrorOf("<a>\n<b>\n</a>"), "m.xml:3: end tag </a> does not match <b> of line 2");
  EXPECT_EQ(ErrorOf("<a>\n<b>"), "m.xml:2: <b> is not closed before the end of the file");
  EXPECT_EQ(ErrorOf("<a/>\n<b/>"), "m.xml:2: a second root element <b>");
  EXPECT_EQ(ErrorOf("text"), "m.xml:1: text outside the root element");
  EXPECT_EQ(ErrorOf("<a>\n<!-- open"), "m.xml:2: unterminated comment");
  EXPECT_EQ(ErrorOf("</a>"), "m.xml:1: end tag </a> without a start tag");
  EXPECT_EQ(ErrorOf(""), "m.xml: no XML element");
}

TEST(ParseXml, NestingIsBounded) {
  std::string deep;
  for (size_t i = 0; i <= kMaxXmlDepth; ++i) deep += "<a>";
  EXPECT_EQ(ErrorOf(deep), "m.xml:1: nesting deeper than 256 elements");
  std::string ok, close;
  for (size_t i = 0; i < kMaxXmlDepth; ++i) {
    ok += "<a>";
    close += "</a>";
  }
  EXPECT_EQ(ErrorOf(ok + close), "");
}

}  // namespace
}  // namespace uniat::io
