#include "io/json_document.h"

#include <algorithm>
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

// The line where nesting first goes deeper than JsonDocument::kMaxDepth:
// brackets outside strings, on any text (valid JSON or not).
int LineOfFirstTooDeep(const std::string& text) {
  int depth = 0, line = 1;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (in_string) {
      if (c == '\\' && i + 1 < text.size()) {
        if (text[++i] == '\n') ++line;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > JsonDocument::kMaxDepth) return line;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return 0;
}

// Thrown by the parser callback where the nesting gets too deep.
struct TooDeep {};

}  // namespace

// Records the line of every value in JsonDocument's node tree. The text is
// valid JSON nested at most kMaxDepth deep (nlohmann parsed it), so the
// scanner can be simple; it still only moves forward and stops at the end.
class LineIndexer {
 public:
  LineIndexer(const std::string& text, JsonDocument* doc) : text_(text), doc_(doc) {}

  void Run() {
    SkipSpace();
    if (pos_ >= text_.size()) return;
    StartValue(line_, 0, 0);
    while (!stack_.empty() && pos_ < text_.size()) {
      SkipSpace();
      if (pos_ < text_.size() && text_[pos_] == ',') {
        ++pos_;
        SkipSpace();
      }
      if (pos_ >= text_.size()) break;
      const char c = text_[pos_];
      if (c == '}' || c == ']') {
        ++pos_;
        Close();
      } else if (doc_->nodes_[stack_.back().node].is_object) {
        const int key_line = line_;
        const uint32_t key_begin = static_cast<uint32_t>(doc_->keys_.size());
        String(&doc_->keys_);
        const uint32_t key_size = static_cast<uint32_t>(doc_->keys_.size()) - key_begin;
        SkipSpace();
        if (pos_ < text_.size() && text_[pos_] == ':') ++pos_;
        SkipSpace();
        // A value that starts on the next line belongs to its key's line too.
        StartValue(key_line, key_begin, key_size);
      } else {
        StartValue(line_, 0, 0);
      }
    }
    while (!stack_.empty()) Close();  // (not reached for valid JSON)
  }

 private:
  struct Open {
    uint32_t node;
    size_t pending_begin;  // its children so far: pending_[pending_begin ..]
  };

  void SkipSpace() {
    while (pos_ < text_.size() &&
           (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' ||
            text_[pos_] == '\r')) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }

  // A new node for the value at pos_; containers are opened, scalars skipped.
  void StartValue(int line, uint32_t key_begin, uint32_t key_size) {
    const uint32_t index = static_cast<uint32_t>(doc_->nodes_.size());
    JsonDocument::Node node;
    node.line = line;
    node.key_begin = key_begin;
    node.key_size = key_size;
    const char c = text_[pos_];
    node.is_object = c == '{';
    doc_->nodes_.push_back(node);
    if (!stack_.empty()) pending_.push_back(index);
    if (c == '{' || c == '[') {
      ++pos_;
      stack_.push_back({index, pending_.size()});
    } else if (c == '"') {
      String(nullptr);
    } else {
      const size_t start = pos_;
      while (pos_ < text_.size() && text_[pos_] != ',' && text_[pos_] != '}' &&
             text_[pos_] != ']' && text_[pos_] != ' ' && text_[pos_] != '\n' &&
             text_[pos_] != '\t' && text_[pos_] != '\r') {
        ++pos_;
      }
      if (pos_ == start) ++pos_;  // always move on
    }
  }

  // Ends the innermost container: its children go to children_ (an
  // object's sorted by key, stable, so that the last duplicate is last).
  void Close() {
    const Open open = stack_.back();
    stack_.pop_back();
    const auto begin = pending_.begin() + static_cast<std::ptrdiff_t>(open.pending_begin);
    JsonDocument::Node& node = doc_->nodes_[open.node];
    if (node.is_object) {
      const std::string& keys = doc_->keys_;
      const auto& nodes = doc_->nodes_;
      std::stable_sort(begin, pending_.end(), [&](uint32_t a, uint32_t b) {
        return keys.compare(nodes[a].key_begin, nodes[a].key_size, keys, nodes[b].key_begin,
                            nodes[b].key_size) < 0;
      });
    }
    node.first_child = static_cast<uint32_t>(doc_->children_.size());
    node.num_children = static_cast<uint32_t>(pending_.end() - begin);
    doc_->children_.insert(doc_->children_.end(), begin, pending_.end());
    pending_.erase(begin, pending_.end());
  }

  // Decodes a JSON string as nlohmann does (escapes, \\u and four hex digits with
  // surrogate pairs, to UTF-8), so that keys match their JSON pointers. out:
  // appended to (nullptr: skipped).
  void String(std::string* out) {
    std::string ignored;
    std::string& o = out != nullptr ? *out : ignored;
    ++pos_;  // opening quote
    while (pos_ < text_.size() && text_[pos_] != '"') {
      if (text_[pos_] != '\\' || pos_ + 1 >= text_.size()) {
        if (out != nullptr) o += text_[pos_];
        ++pos_;
        continue;
      }
      const char e = text_[pos_ + 1];
      pos_ += 2;
      if (out == nullptr) {
        continue;  // (\uXXXX: its hex digits are plain characters)
      }
      switch (e) {
        case 'n': o += '\n'; break;
        case 't': o += '\t'; break;
        case 'r': o += '\r'; break;
        case 'b': o += '\b'; break;
        case 'f': o += '\f'; break;
        case 'u': AppendUtf8(Hex4(), &o); break;
        default: o += e; break;
      }
    }
    ++pos_;  // closing quote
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

  const std::string& text_;
  JsonDocument* doc_;
  std::vector<Open> stack_;
  std::vector<uint32_t> pending_;  // children of the open containers, innermost last
  size_t pos_ = 0;
  int line_ = 1;
};

JsonDocument JsonDocument::Read(const std::string& path) {
  RefuseFolder(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReadError(path, 0, "cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ReadError(path, 0, "read error");
  return Parse(text.str(), path);
}

JsonDocument JsonDocument::Parse(const std::string& text, const std::string& path) {
  JsonDocument doc;
  doc.path_ = path;
  // Depth 0 is the root: a container opened at depth kMaxDepth would be
  // level kMaxDepth + 1. Thrown before nlohmann builds it.
  const nlohmann::json::parser_callback_t limit_depth =
      [](int depth, nlohmann::json::parse_event_t event, nlohmann::json&) {
        if ((event == nlohmann::json::parse_event_t::object_start ||
             event == nlohmann::json::parse_event_t::array_start) &&
            depth >= kMaxDepth) {
          throw TooDeep{};
        }
        return true;
      };
  try {
    doc.root_ = nlohmann::json::parse(text, limit_depth);
  } catch (const TooDeep&) {
    throw ReadError(path, LineOfFirstTooDeep(text),
                    "nesting deeper than " + std::to_string(kMaxDepth) +
                        " (arrays and objects inside each other)");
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
  LineIndexer(text, &doc).Run();
  return doc;
}

int JsonDocument::LineOf(const std::string& pointer) const {
  if (nodes_.empty()) return 0;
  uint32_t at = 0;  // the root
  size_t pos = 0;
  std::string token;
  while (pos < pointer.size() && pointer[pos] == '/') {
    // The next reference token, unescaped (RFC 6901: ~1 is '/', ~0 is '~').
    const size_t end = std::min(pointer.find('/', pos + 1), pointer.size());
    token.clear();
    for (size_t i = pos + 1; i < end; ++i) {
      if (pointer[i] == '~' && i + 1 < end && (pointer[i + 1] == '0' || pointer[i + 1] == '1')) {
        token += pointer[++i] == '0' ? '~' : '/';
      } else {
        token += pointer[i];
      }
    }
    pos = end;
    const Node& node = nodes_[at];
    const uint32_t* first = children_.data() + node.first_child;
    const uint32_t* last = first + node.num_children;
    if (node.is_object) {
      // The last child whose key equals the token.
      const uint32_t* it = std::upper_bound(first, last, token, [&](const std::string& t, uint32_t c) {
        return keys_.compare(nodes_[c].key_begin, nodes_[c].key_size, t) > 0;
      });
      if (it == first) break;
      const Node& child = nodes_[*(it - 1)];
      if (keys_.compare(child.key_begin, child.key_size, token) != 0) break;
      at = *(it - 1);
    } else {
      // An array index: decimal digits without a leading zero.
      const bool index = !token.empty() && token.size() <= 10 &&
                         std::all_of(token.begin(), token.end(), [](char c) { return c >= '0' && c <= '9'; }) &&
                         (token.size() == 1 || token[0] != '0');
      if (!index) break;
      const unsigned long i = std::stoul(token);
      if (i >= node.num_children) break;
      at = first[i];
    }
  }
  return nodes_[at].line;
}

void JsonDocument::Fail(const std::string& pointer, const std::string& message) const {
  throw ReadError(path_, LineOf(pointer), message);
}

}  // namespace uniat::io
