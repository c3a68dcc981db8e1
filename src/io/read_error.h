// Errors from input files: "path:line: what is wrong" (line 0: the file as a
// whole, printed as "path: what is wrong").

#ifndef UNIAT_IO_READ_ERROR_H_
#define UNIAT_IO_READ_ERROR_H_

#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace uniat::io {

class ReadError : public std::runtime_error {
 public:
  ReadError(const std::string& path, int line, const std::string& message)
      : std::runtime_error(Format(path, line, message)), path_(path), line_(line) {}
  const std::string& path() const { return path_; }
  int line() const { return line_; }

  static std::string Format(const std::string& path, int line, const std::string& message) {
    return line > 0 ? path + ":" + std::to_string(line) + ": " + message : path + ": " + message;
  }

 private:
  std::string path_;
  int line_;
};

// Throws ReadError(path, 0, "is a folder, not a file") for a folder: on
// Linux std::ifstream opens one and reads nothing, which a reader would
// report as an empty or truncated file.
inline void RefuseFolder(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ReadError(path, 0, "is a folder, not a file");
}

}  // namespace uniat::io

#endif  // UNIAT_IO_READ_ERROR_H_
