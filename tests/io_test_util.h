// Header-only helpers of the io, adjust and cli-layer tests.
//
// - ScopedTempDir: a fresh directory (mkdtemp under ::testing::TempDir()),
//   removed with its content at the end of the test.
// - WriteTextFile / ReadTextFile / LineContaining: fixtures written by the
//   test, and the 1-based line of a marker in a text, so that expected error
//   lines are found from the fixture rather than counted by hand.
// - ReadErrorAt: runs a callable, expects it to throw io::ReadError and checks
//   its path, line and message (and the "path:line: message" format).
// - DemoProjectPath / DemoProjectJson: the embedded demo block
//   (data/synthetic/frame-demo), found through UNIAT_SOURCE_DIR; the JSON
//   variant has absolute table paths so that it can be edited and parsed
//   from anywhere (e.g. without its object system).

#ifndef UNIAT_TESTS_IO_TEST_UTIL_H_
#define UNIAT_TESTS_IO_TEST_UTIL_H_

#include <stdlib.h>  // mkdtemp

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/read_error.h"

namespace uniat::testing {

class ScopedTempDir {
 public:
  ScopedTempDir() {
    std::string base = ::testing::TempDir();
    if (base.empty()) base = "/tmp/";
    if (base.back() != '/') base += '/';
    std::string pattern = base + "uniat_test_" + std::string(6, 'X');  // mkdtemp template
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    const char* made = ::mkdtemp(buffer.data());
    if (made == nullptr) {
      ADD_FAILURE() << "mkdtemp(" << pattern << ") failed";
      path_ = base;
      owned_ = false;
    } else {
      path_ = made;
    }
  }
  ~ScopedTempDir() {
    if (!owned_) return;
    std::error_code ec;
    std::filesystem::permissions(path_, std::filesystem::perms::owner_all,
                                 std::filesystem::perm_options::add, ec);
    std::filesystem::remove_all(path_, ec);
  }
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;

  const std::string& path() const { return path_; }
  // path()/name.
  std::string File(const std::string& name) const { return path_ + "/" + name; }
  // The names of all entries in the directory (not recursive), sorted.
  std::vector<std::string> Entries() const {
    std::vector<std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(path_)) {
      out.push_back(e.path().filename().string());
    }
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  std::string path_;
  bool owned_ = true;
};

inline void WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  ASSERT_TRUE(out) << "cannot write the fixture " << path;
  out << text;
}

inline std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The 1-based line of the first occurrence of `marker` in `text` (0 if absent).
inline int LineContaining(const std::string& text, const std::string& marker) {
  const size_t at = text.find(marker);
  if (at == std::string::npos) return 0;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

// Expects `f()` to throw io::ReadError naming `path` and `line`, whose
// message contains `message_part`, formatted "path:line: message" (or
// "path: message" for line 0).
template <class F>
::testing::AssertionResult ReadErrorAt(F&& f, const std::string& path, int line,
                                       const std::string& message_part) {
  try {
    f();
  } catch (const io::ReadError& e) {
    const std::string what = e.what();
    const std::string prefix =
        line > 0 ? path + ":" + std::to_string(line) + ": " : path + ": ";
    if (e.path() != path || e.line() != line || what.rfind(prefix, 0) != 0 ||
        what.find(message_part) == std::string::npos) {
      return ::testing::AssertionFailure()
             << "ReadError \"" << what << "\" (path " << e.path() << ", line " << e.line()
             << "), expected " << prefix << "... containing \"" << message_part << "\"";
    }
    return ::testing::AssertionSuccess() << what;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure()
           << "threw a non-ReadError: " << e.what() << " (expected " << path << ":" << line
           << ": ..." << message_part << ")";
  }
  return ::testing::AssertionFailure()
         << "did not throw (expected " << path << ":" << line << ": ..." << message_part << ")";
}

#ifdef UNIAT_SOURCE_DIR
inline std::string DemoDir() {
  return std::string(UNIAT_SOURCE_DIR) + "/data/synthetic/frame-demo";
}
inline std::string DemoProjectPath() { return DemoDir() + "/project.json"; }
// The demo project as JSON with absolute "images" and "points" paths.
inline nlohmann::json DemoProjectJson() {
  std::ifstream in(DemoProjectPath());
  nlohmann::json j = nlohmann::json::parse(in);
  j["images"] = DemoDir() + "/" + j["images"].get<std::string>();
  j["points"] = DemoDir() + "/" + j["points"].get<std::string>();
  return j;
}
#endif

}  // namespace uniat::testing

#endif  // UNIAT_TESTS_IO_TEST_UTIL_H_
