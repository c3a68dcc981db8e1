// io/atomic_file.h: WriteFileAtomically writes beside the target and renames
// over it; a failure throws std::runtime_error naming the path and leaves
// neither a half-written target nor a temporary file.

#include "io/atomic_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io_test_util.h"

namespace uniat::io {
namespace {

using uniat::testing::ReadTextFile;
using uniat::testing::ScopedTempDir;
using uniat::testing::WriteTextFile;

// Expects WriteFileAtomically(path, ...) to throw a runtime_error whose
// message starts with the path.
::testing::AssertionResult ThrowsNamingPath(const std::string& path) {
  try {
    WriteFileAtomically(path, "content\n");
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    if (what.rfind(path + ": ", 0) != 0) {
      return ::testing::AssertionFailure() << "message does not start with the path: " << what;
    }
    return ::testing::AssertionSuccess() << what;
  }
  return ::testing::AssertionFailure() << "did not throw for " << path;
}

TEST(WriteFileAtomically, WritesTheContent) {
  ScopedTempDir dir;
  const std::string path = dir.File("out.json");
  const std::string content = "{\n \"ok\": true\n}\n";
  WriteFileAtomically(path, content);
  EXPECT_EQ(ReadTextFile(path), content);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"out.json"});  // no temporary left
}

TEST(WriteFileAtomically, WritesBinaryAndEmptyContentExactly) {
  ScopedTempDir dir;
  const std::string binary("a\0b\r\n\xff", 6);
  WriteFileAtomically(dir.File("bin"), binary);
  EXPECT_EQ(ReadTextFile(dir.File("bin")), binary);
  WriteFileAtomically(dir.File("empty"), "");
  EXPECT_TRUE(std::filesystem::exists(dir.File("empty")));
  EXPECT_EQ(std::filesystem::file_size(dir.File("empty")), 0u);
}

TEST(WriteFileAtomically, ReplacesAnExistingFile) {
  ScopedTempDir dir;
  const std::string path = dir.File("report.txt");
  WriteTextFile(path, std::string(10000, 'x'));  // longer than the new content
  WriteFileAtomically(path, "short\n");
  EXPECT_EQ(ReadTextFile(path), "short\n");
  WriteFileAtomically(path, "again\n");
  EXPECT_EQ(ReadTextFile(path), "again\n");
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"report.txt"});
}

TEST(WriteFileAtomically, ReplacingDoesNotWriteThroughALink) {
  // rename() replaces the directory entry: a hard link to the old file keeps
  // the old content (readers of the old file never see a partial write).
  ScopedTempDir dir;
  const std::string path = dir.File("a.txt");
  WriteTextFile(path, "old\n");
  std::filesystem::create_hard_link(path, dir.File("b.txt"));
  WriteFileAtomically(path, "new\n");
  EXPECT_EQ(ReadTextFile(path), "new\n");
  EXPECT_EQ(ReadTextFile(dir.File("b.txt")), "old\n");
}

TEST(WriteFileAtomically, NonexistentDirectoryThrowsWithThePathAndLeavesNothing) {
  ScopedTempDir dir;
  const std::string path = dir.File("no/such/dir/out.json");
  EXPECT_TRUE(ThrowsNamingPath(path));
  EXPECT_FALSE(std::filesystem::exists(dir.File("no")));
  EXPECT_TRUE(dir.Entries().empty());
}

TEST(WriteFileAtomically, PathBelowARegularFileThrows) {
  // ENOTDIR: unwritable even for root.
  ScopedTempDir dir;
  WriteTextFile(dir.File("file"), "x");
  EXPECT_TRUE(ThrowsNamingPath(dir.File("file/out.json")));
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"file"});
  EXPECT_EQ(ReadTextFile(dir.File("file")), "x");
}

TEST(WriteFileAtomically, TargetThatIsADirectoryThrowsAndRemovesTheTemporary) {
  // The temporary is written, the rename fails: the temporary must go.
  ScopedTempDir dir;
  std::filesystem::create_directory(dir.File("target"));
  WriteTextFile(dir.File("target/inside"), "keep");
  EXPECT_TRUE(ThrowsNamingPath(dir.File("target")));
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"target"});
  EXPECT_EQ(ReadTextFile(dir.File("target/inside")), "keep");
}

TEST(WriteFileAtomically, ReadOnlyDirectoryThrowsAndLeavesNoTemporary) {
  ScopedTempDir dir;
  const std::string ro = dir.File("ro");
  std::filesystem::create_directory(ro);
  WriteTextFile(ro + "/existing.json", "old\n");
  ASSERT_EQ(::chmod(ro.c_str(), 0555), 0);
  if (::access(ro.c_str(), W_OK) == 0) {
    ::chmod(ro.c_str(), 0755);
    GTEST_SKIP() << "running with permission to write into a 0555 directory (root?)";
  }
  EXPECT_TRUE(ThrowsNamingPath(ro + "/existing.json"));
  EXPECT_TRUE(ThrowsNamingPath(ro + "/new.json"));
  ::chmod(ro.c_str(), 0755);
  std::vector<std::string> entries;
  for (const auto& e : std::filesystem::directory_iterator(ro)) {
    entries.push_back(e.path().filename().string());
  }
  EXPECT_EQ(entries, std::vector<std::string>{"existing.json"});
  EXPECT_EQ(ReadTextFile(ro + "/existing.json"), "old\n");
}

}  // namespace
}  // namespace uniat::io
