// Helpers shared by the libFuzzer targets (fuzz/README.md).
//
// The readers take paths (tables, BAL, COLMAP folders), so the targets write
// the fuzz input into a scratch folder of their own (under /dev/shm where it
// exists, so no disk is touched), created once per process and removed at a
// normal exit. A reader's exceptions (io::ReadError and the other
// std::exceptions) are its documented refusal and end the input normally;
// crashes, sanitizer reports, timeouts and out-of-memory are the bugs
// libFuzzer reports.

#ifndef UNIAT_FUZZ_FUZZ_UTIL_H_
#define UNIAT_FUZZ_FUZZ_UTIL_H_

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <unistd.h>

namespace uniat::fuzz {

// A folder of this process, e.g. /dev/shm/uniat-fuzz-bal-1234.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name) {
    const std::filesystem::path root =
        std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
    path_ = (root / ("uniat-fuzz-" + name + "-" + std::to_string(::getpid()))).string();
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::string& path() const { return path_; }
  // Copies the files of `folder` into this one.
  void CopyFilesOf(const std::string& folder) const {
    for (const auto& entry : std::filesystem::directory_iterator(folder)) {
      std::filesystem::copy_file(entry.path(), File(entry.path().filename().string()),
                                 std::filesystem::copy_options::overwrite_existing);
    }
  }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Writes `size` bytes to `path` (replacing it); aborts if it cannot, which is
// a fault of the harness, not of a reader.
inline void WriteFile(const std::string& path, const uint8_t* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) std::abort();
}
inline void WriteFile(const std::string& path, const std::string& text) {
  WriteFile(path, reinterpret_cast<const uint8_t*>(text.data()), text.size());
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) std::abort();
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Writes the parts of `input` separated by `separator` as the files
// `names` of `dir` (a folder's files joined into one fuzz input); parts that
// are missing are empty files, the last name takes the rest.
template <size_t N>
void WriteParts(const ScratchDir& dir, const std::string& input, const std::string& separator,
                const char* const (&names)[N]) {
  size_t begin = 0;
  for (size_t k = 0; k < N; ++k) {
    size_t end = k + 1 < N ? input.find(separator, begin) : std::string::npos;
    if (end == std::string::npos) end = input.size();
    const size_t from = std::min(begin, input.size());
    WriteFile(dir.File(names[k]), input.substr(from, end - from));
    begin = end + separator.size();
  }
}

// The end of an input a reader refused: silent, or its message on stderr
// where UNIAT_FUZZ_VERBOSE is set (to see how deep the seeds reach).
inline int Refused(const std::exception& e) {
  static const bool verbose = std::getenv("UNIAT_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "refused: %s\n", e.what());
  return 0;
}

inline std::string AsString(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace uniat::fuzz

#endif  // UNIAT_FUZZ_FUZZ_UTIL_H_
