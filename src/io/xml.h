// A small XML reader for metadata files (RPC XML layouts, DigitalGlobe/Maxar
// <isd>, DIMAP): elements with their character data and start line. No DTDs;
// entities beyond the five predefined ones are not expanded; attributes are
// skipped; CDATA sections are text. Errors are io::ReadError with file:line;
// nesting is bounded (kMaxXmlDepth) so that the recursive walks and the
// tree's destruction stay bounded whatever the input.
#ifndef UNIAT_IO_XML_H_
#define UNIAT_IO_XML_H_

#include <memory>
#include <string>
#include <vector>

namespace uniat::io {

struct XmlElement {
  std::string name;
  std::string text;  // character data directly inside (concatenated)
  int line = 0;      // line of the start tag
  std::vector<std::unique_ptr<XmlElement>> children;
  const XmlElement* parent = nullptr;

  // The first child named n, or nullptr.
  const XmlElement* Child(const std::string& n) const;
  // Every child named n, in order.
  std::vector<const XmlElement*> All(const std::string& n) const;
  // The first descendant named n (depth first), or nullptr.
  const XmlElement* Descendant(const std::string& n) const;
};

// Metadata files nest a handful of elements deep.
constexpr size_t kMaxXmlDepth = 256;

// The tree of `text`, read from `path` (for messages); throws ReadError.
std::unique_ptr<XmlElement> ParseXml(const std::string& text, const std::string& path);

}  // namespace uniat::io

#endif  // UNIAT_IO_XML_H_
