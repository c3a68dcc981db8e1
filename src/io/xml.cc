#include "io/xml.h"

#include <algorithm>
#include <cctype>

#include "io/read_error.h"
#include "io/text_util.h"

namespace uniat::io {

const XmlElement* XmlElement::Child(const std::string& n) const {
  for (const auto& c : children) {
    if (c->name == n) return c.get();
  }
  return nullptr;
}

std::vector<const XmlElement*> XmlElement::All(const std::string& n) const {
  std::vector<const XmlElement*> out;
  for (const auto& c : children) {
    if (c->name == n) out.push_back(c.get());
  }
  return out;
}

const XmlElement* XmlElement::Descendant(const std::string& n) const {
  for (const auto& c : children) {
    if (c->name == n) return c.get();
    if (const XmlElement* d = c->Descendant(n)) return d;
  }
  return nullptr;
}

std::unique_ptr<XmlElement> ParseXml(const std::string& s, const std::string& path) {
  std::unique_ptr<XmlElement> root;
  std::vector<XmlElement*> stack;
  int line = 1;
  size_t pos = 0;
  auto advance_to = [&](size_t end) {  // move pos to end, counting lines
    for (; pos < end && pos < s.size(); ++pos) {
      if (s[pos] == '\n') ++line;
    }
  };
  auto skip_past = [&](const char* marker, const char* what) {
    const int start_line = line;
    const size_t end = s.find(marker, pos);
    if (end == std::string::npos) {
      throw ReadError(path, start_line, std::string("unterminated ") + what);
    }
    advance_to(end + std::char_traits<char>::length(marker));
  };
  while (pos < s.size()) {
    if (s[pos] != '<') {
      const size_t end = std::min(s.find('<', pos), s.size());
      const std::string chunk = s.substr(pos, end - pos);
      if (!stack.empty()) {
        stack.back()->text += chunk;
      } else if (!Trim(chunk).empty()) {
        throw ReadError(path, line, "text outside the root element");
      }
      advance_to(end);
      continue;
    }
    if (s.compare(pos, 4, "<!--") == 0) {
      skip_past("-->", "comment");
    } else if (s.compare(pos, 9, "<![CDATA[") == 0) {
      const size_t end = s.find("]]>", pos);
      if (end == std::string::npos) throw ReadError(path, line, "unterminated CDATA section");
      if (!stack.empty()) stack.back()->text += s.substr(pos + 9, end - pos - 9);
      advance_to(end + 3);
    } else if (s.compare(pos, 2, "<?") == 0) {
      skip_past("?>", "processing instruction");
    } else if (s.compare(pos, 2, "<!") == 0) {
      skip_past(">", "declaration");
    } else if (s.compare(pos, 2, "</") == 0) {
      const int tag_line = line;
      const size_t end = s.find('>', pos);
      if (end == std::string::npos) throw ReadError(path, tag_line, "unterminated end tag");
      const std::string name = Trim(s.substr(pos + 2, end - pos - 2));
      if (stack.empty()) {
        throw ReadError(path, tag_line, "end tag </" + name + "> without a start tag");
      }
      if (stack.back()->name != name) {
        throw ReadError(path, tag_line, "end tag </" + name + "> does not match <" +
                                            stack.back()->name + "> of line " +
                                            std::to_string(stack.back()->line));
      }
      stack.pop_back();
      advance_to(end + 1);
    } else {
      const int tag_line = line;
      size_t i = pos + 1;
      while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i])) && s[i] != '>' &&
             s[i] != '/') {
        ++i;
      }
      const std::string name = s.substr(pos + 1, i - pos - 1);
      if (name.empty()) throw ReadError(path, tag_line, "malformed tag");
      // Attributes: skip to the '>' outside quotes.
      char quote = 0;
      while (i < s.size() && (quote != 0 || s[i] != '>')) {
        if (quote == 0 && (s[i] == '"' || s[i] == '\'')) {
          quote = s[i];
        } else if (quote != 0 && s[i] == quote) {
          quote = 0;
        }
        ++i;
      }
      if (i >= s.size()) throw ReadError(path, tag_line, "unterminated start tag <" + name);
      const bool self_closing = s[i - 1] == '/';
      auto element = std::make_unique<XmlElement>();
      element->name = name;
      element->line = tag_line;
      XmlElement* raw = element.get();
      if (stack.empty()) {
        if (root) throw ReadError(path, tag_line, "a second root element <" + name + ">");
        root = std::move(element);
      } else {
        raw->parent = stack.back();
        stack.back()->children.push_back(std::move(element));
      }
      if (!self_closing) {
        // The tree is walked and freed recursively: bounded here.
        if (stack.size() >= kMaxXmlDepth) {
          throw ReadError(path, tag_line, "nesting deeper than " + std::to_string(kMaxXmlDepth) +
                                              " elements");
        }
        stack.push_back(raw);
      }
      advance_to(i + 1);
    }
  }
  if (!stack.empty()) {
    throw ReadError(path, stack.back()->line,
                    "<" + stack.back()->name + "> is not closed before the end of the file");
  }
  if (!root) throw ReadError(path, 0, "no XML element");
  return root;
}

}  // namespace uniat::io
