// Errors from input files: "path:line: what is wrong" (line 0: the file as a
// whole, printed as "path: what is wrong").

#ifndef UNIAT_IO_READ_ERROR_H_
#define UNIAT_IO_READ_ERROR_H_

#include <stdexcept>
#include <string>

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

}  // namespace uniat::io

#endif  // UNIAT_IO_READ_ERROR_H_
