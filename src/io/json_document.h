// A JSON file that remembers where each value stands, so that errors about
// its content name the line: "project.json:14: camera 'dmc': 'c' must be > 0".

#ifndef UNIAT_IO_JSON_DOCUMENT_H_
#define UNIAT_IO_JSON_DOCUMENT_H_

#include <map>
#include <string>

#include <nlohmann/json.hpp>

namespace uniat::io {

class JsonDocument {
 public:
  // Reads and parses `path`; throws ReadError (with the line of a syntax error).
  static JsonDocument Read(const std::string& path);
  // Parses text (path only names it in errors).
  static JsonDocument Parse(const std::string& text, const std::string& path);

  const nlohmann::json& root() const { return root_; }
  const std::string& path() const { return path_; }
  // The line of the value at a JSON pointer ("/cameras/0/c"), or of the
  // nearest enclosing value that was found; 0 if unknown.
  int LineOf(const std::string& pointer) const;
  // Throws ReadError(path, LineOf(pointer), message).
  [[noreturn]] void Fail(const std::string& pointer, const std::string& message) const;

 private:
  nlohmann::json root_;
  std::string path_;
  std::map<std::string, int> lines_;
};

}  // namespace uniat::io

#endif  // UNIAT_IO_JSON_DOCUMENT_H_
