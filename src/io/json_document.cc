#include "io/json_document.h"

#include <fstream>
#include <sstream>
#include <vector>

#include "io/read_error.h"

namespace uniat::io {
namespace {

int LineAtByte(const std::string& text, size_t byte) {
  int line = 1;
  for (size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') ++line;
  }
  return line;
}

std::string EscapePointerToken(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

// Records the line of every value by JSON pointer. The text is known to be
// valid JSON (nlohmann parsed it), so the scanner can be simple.
class LineIndexer {
 public:
  LineIndexer(const std::string& text, std::map<std::string, int>* lines)
      : text_(text), lines_(lines) {}

  void Run() {
    SkipSpace();
    Value("");
  }

 private:
  void SkipSpace() {
    while (pos_ < text_.size() &&
           (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' ||
            text_[pos_] == '\r')) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }

  // Decodes a JSON string as nlohmann does (escapes, \\u and four hex digits with
  // surrogate pairs, to UTF-8), so that keys match their JSON pointers.
  std::string String() {
    std::string out;
    ++pos_;  // opening quote
    while (pos_ < text_.size() && text_[pos_] != '"') {
      if (text_[pos_] != '\\' || pos_ + 1 >= text_.size()) {
        out += text_[pos_++];
        continue;
      }
      const char e = text_[pos_ + 1];
      pos_ += 2;
      switch (e) {
        case 'n': out += '\n'; break;
        case 't': out += '\t'; break;
        case 'r': out += '\r'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'u': AppendUtf8(Hex4(), &out); break;
        default: out += e; break;
      }
    }
    ++pos_;  // closing quote
    return out;
  }

  unsigned Hex4() {
    unsigned v = 0;
    for (int i = 0; i < 4 && pos_ < text_.size(); ++i, ++pos_) {
      const char c = text_[pos_];
      v = v * 16 + (c >= '0' && c <= '9' ? c - '0' : (c | 32) - 'a' + 10);
    }
    if (v >= 0xD800 && v <= 0xDBFF && pos_ + 1 < text_.size() && text_[pos_] == '\\' &&
        text_[pos_ + 1] == 'u') {
      pos_ += 2;
      const unsigned low = Hex4();
      v = 0x10000 + ((v - 0xD800) << 10) + (low - 0xDC00);
    }
    return v;
  }

  static void AppendUtf8(unsigned cp, std::string* out) {
    if (cp < 0x80) {
      *out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      *out += static_cast<char>(0xC0 | (cp >> 6));
      *out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      *out += static_cast<char>(0xE0 | (cp >> 12));
      *out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      *out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      *out += static_cast<char>(0xF0 | (cp >> 18));
      *out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      *out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      *out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  void Value(const std::string& pointer) {
    (*lines_)[pointer] = line_;
    if (pos_ >= text_.size()) return;
    const char c = text_[pos_];
    if (c == '{') {
      ++pos_;
      SkipSpace();
      while (pos_ < text_.size() && text_[pos_] != '}') {
        const int key_line = line_;
        const std::string key = String();
        SkipSpace();
        ++pos_;  // ':'
        SkipSpace();
        const std::string child = pointer + "/" + EscapePointerToken(key);
        Value(child);
        // A value that starts on the next line belongs to its key's line too.
        if ((*lines_)[child] != key_line) (*lines_)[child] = key_line;
        SkipSpace();
        if (pos_ < text_.size() && text_[pos_] == ',') {
          ++pos_;
          SkipSpace();
        }
      }
      ++pos_;
    } else if (c == '[') {
      ++pos_;
      SkipSpace();
      int index = 0;
      while (pos_ < text_.size() && text_[pos_] != ']') {
        Value(pointer + "/" + std::to_string(index++));
        SkipSpace();
        if (pos_ < text_.size() && text_[pos_] == ',') {
          ++pos_;
          SkipSpace();
        }
      }
      ++pos_;
    } else if (c == '"') {
      String();
    } else {
      while (pos_ < text_.size() && text_[pos_] != ',' && text_[pos_] != '}' &&
             text_[pos_] != ']' && text_[pos_] != ' ' && text_[pos_] != '\n' &&
             text_[pos_] != '\t' && text_[pos_] != '\r') {
        ++pos_;
      }
    }
  }

  const std::string& text_;
  std::map<std::string, int>* lines_;
  size_t pos_ = 0;
  int line_ = 1;
};

}  // namespace

JsonDocument JsonDocument::Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReadError(path, 0, "cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return Parse(text.str(), path);
}

JsonDocument JsonDocument::Parse(const std::string& text, const std::string& path) {
  JsonDocument doc;
  doc.path_ = path;
  try {
    doc.root_ = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    // nlohmann's message: "[json.exception.parse_error.101] parse error at line L, column C: ..."
    const size_t colon = what.find(": ", what.find("column"));
    std::string message = colon != std::string::npos ? what.substr(colon + 2) : what;
    throw ReadError(path, LineAtByte(text, e.byte > 0 ? e.byte - 1 : 0),
                    "malformed JSON: " + message);
  } catch (const nlohmann::json::exception& e) {
    // E.g. out_of_range.406 "number overflow parsing '1e999'": no position,
    // so find the quoted token in the text.
    std::string what = e.what();
    const size_t bracket = what.find("] ");
    const std::string message = bracket != std::string::npos ? what.substr(bracket + 2) : what;
    int line = 0;
    const size_t q1 = message.find('\''), q2 = message.rfind('\'');
    if (q1 != std::string::npos && q2 > q1) {
      const size_t at = text.find(message.substr(q1 + 1, q2 - q1 - 1));
      if (at != std::string::npos) line = LineAtByte(text, at);
    }
    throw ReadError(path, line, "malformed JSON: " + message);
  }
  LineIndexer(text, &doc.lines_).Run();
  return doc;
}

int JsonDocument::LineOf(const std::string& pointer) const {
  std::string p = pointer;
  while (true) {
    auto it = lines_.find(p);
    if (it != lines_.end()) return it->second;
    if (p.empty()) return 0;
    const size_t slash = p.rfind('/');
    p = slash == std::string::npos ? "" : p.substr(0, slash);
  }
}

void JsonDocument::Fail(const std::string& pointer, const std::string& message) const {
  throw ReadError(path_, LineOf(pointer), message);
}

}  // namespace uniat::io
