// A JSON file that remembers where each value stands, so that errors about
// its content name the line: "project.json:14: camera 'dmc': 'c' must be > 0".
//
// Hostile input: arrays and objects nested deeper than kMaxDepth are refused
// ("file:line: nesting deeper than 256") while nlohmann parses, before the
// document is built, so that nothing downstream (copies, comparisons, dumps:
// nlohmann recurses there) sees a deep document. The line index is built by
// one pass over the text with an explicit stack; its memory is linear in the
// size of the file (a node of 24 bytes per value, each key stored once).

#ifndef UNIAT_IO_JSON_DOCUMENT_H_
#define UNIAT_IO_JSON_DOCUMENT_H_

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace uniat::io {

class JsonDocument {
 public:
  // The deepest nesting of arrays and objects accepted (the root counts 1).
  // A uniat project needs 5 levels; 256 leaves room for anything a person
  // writes and refuses generated garbage.
  static constexpr int kMaxDepth = 256;

  // Reads and parses `path`; throws ReadError (with the line of a syntax error).
  static JsonDocument Read(const std::string& path);
  // Parses text (path only names it in errors).
  static JsonDocument Parse(const std::string& text, const std::string& path);

  const nlohmann::json& root() const { return root_; }
  const std::string& path() const { return path_; }
  // The line of the value at a JSON pointer ("/cameras/0/c"), or of the
  // nearest enclosing value that was found; 0 if unknown. A member's value
  // has its key's line.
  int LineOf(const std::string& pointer) const;
  // Throws ReadError(path, LineOf(pointer), message).
  [[noreturn]] void Fail(const std::string& pointer, const std::string& message) const;

 private:
  friend class LineIndexer;
  // One value of the document. An object's children are sorted by key (a
  // duplicate key: the last one counts, as in nlohmann's document).
  struct Node {
    int line = 0;
    uint32_t first_child = 0, num_children = 0;  // a range of children_
    uint32_t key_begin = 0, key_size = 0;        // a member's decoded key in keys_
    bool is_object = false;
  };

  nlohmann::json root_;
  std::string path_;
  std::vector<Node> nodes_;         // nodes_[0]: the root
  std::vector<uint32_t> children_;  // node indices, each container's contiguous
  std::string keys_;                // every member's decoded key, concatenated
};

}  // namespace uniat::io

#endif  // UNIAT_IO_JSON_DOCUMENT_H_
