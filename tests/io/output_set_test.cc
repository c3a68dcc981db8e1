// io/output_set.h: an output set is staged beside its target and swapped in
// whole; a run that fails before Commit leaves the old set as it was; files
// of the folder that were not part of the old set are kept; no output may
// be, contain or lie inside an input.

#include "io/output_set.h"

#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/atomic_file.h"
#include "io_test_util.h"

namespace uniat::io {
namespace {

namespace fs = std::filesystem;
using uniat::testing::ReadTextFile;
using uniat::testing::ScopedTempDir;
using uniat::testing::WriteTextFile;

// Entries of `dir` whose names start with `prefix` (staging leftovers).
int CountStartingWith(const std::string& dir, const std::string& prefix) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    n += e.path().filename().string().rfind(prefix, 0) == 0 ? 1 : 0;
  }
  return n;
}

void WriteSet(const std::string& target, const std::string& content) {
  OutputSet set;
  std::string error;
  ASSERT_TRUE(set.Begin(target, {}, &error)) << error;
  WriteFileAtomically(set.staging() + "/report.md", content);
  WriteFileAtomically(set.staging() + "/points.txt", content);
  ASSERT_TRUE(set.Commit(&error)) << error;
}

TEST(OutputSet, NewTargetGetsTheSetAndAManifestAndNoStagingIsLeft) {
  ScopedTempDir tmp;
  const std::string target = tmp.path() + "/out";
  WriteSet(target, "one\n");
  EXPECT_EQ(ReadTextFile(target + "/report.md"), "one\n");
  const std::string manifest = ReadTextFile(target + "/" + kOutputManifest);
  EXPECT_NE(manifest.find("report.md\n"), std::string::npos);
  EXPECT_NE(manifest.find("points.txt\n"), std::string::npos);
  EXPECT_EQ(CountStartingWith(tmp.path(), ".out.uniat-"), 0);
}

TEST(OutputSet, ASecondRunReplacesTheOldSetAndKeepsAUsersFiles) {
  ScopedTempDir tmp;
  const std::string target = tmp.path() + "/out";
  WriteSet(target, "one\n");
  WriteTextFile(target + "/notes.txt", "mine\n");
  {
    OutputSet set;
    std::string error;
    ASSERT_TRUE(set.Begin(target, {}, &error)) << error;
    WriteFileAtomically(set.staging() + "/report.md", "two\n");  // points.txt not written again
    ASSERT_TRUE(set.Commit(&error)) << error;
  }
  EXPECT_EQ(ReadTextFile(target + "/report.md"), "two\n");
  EXPECT_FALSE(fs::exists(target + "/points.txt")) << "a file of the old set survived into the new";
  EXPECT_EQ(ReadTextFile(target + "/notes.txt"), "mine\n");
  EXPECT_EQ(CountStartingWith(tmp.path(), ".out.uniat-"), 0);
}

TEST(OutputSet, ARunThatFailsBeforeCommitLeavesTheOldSetAndNoStaging) {
  ScopedTempDir tmp;
  const std::string target = tmp.path() + "/out";
  WriteSet(target, "one\n");
  try {
    OutputSet set;
    std::string error;
    ASSERT_TRUE(set.Begin(target, {}, &error)) << error;
    WriteFileAtomically(set.staging() + "/report.md", "half\n");
    throw std::runtime_error("the writer failed half way");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(ReadTextFile(target + "/report.md"), "one\n");
  EXPECT_EQ(ReadTextFile(target + "/points.txt"), "one\n");
  EXPECT_EQ(CountStartingWith(tmp.path(), ".out.uniat-"), 0);
}

TEST(OutputSet, RefusesAFolderItCannotCarryOverAndAFileTarget) {
  ScopedTempDir tmp;
  const std::string target = tmp.path() + "/out";
  fs::create_directories(target + "/report.json");  // a folder where a file goes
  OutputSet set;
  std::string error;
  EXPECT_FALSE(set.Begin(target, {}, &error));
  EXPECT_NE(error.find("report.json: is not a file of a previous output set"), std::string::npos)
      << error;
  EXPECT_TRUE(fs::is_directory(target + "/report.json"));
  WriteTextFile(tmp.path() + "/file", "x\n");
  OutputSet other;
  EXPECT_FALSE(other.Begin(tmp.path() + "/file", {}, &error));
  EXPECT_NE(error.find("exists and is not a folder"), std::string::npos) << error;
  EXPECT_EQ(CountStartingWith(tmp.path(), ".out.uniat-"), 0);
}

TEST(OutputSet, AKilledRunsStagingIsRemovedByTheNextRunAndTheOldSetKept) {
  ScopedTempDir tmp;
  const std::string target = tmp.path() + "/out";
  WriteSet(target, "one\n");
  // What kill -9 between writing and Commit leaves: a staging folder of a
  // process that is gone (pid 2^22 + 1 is above Linux's pid_max default).
  const std::string stale = tmp.path() + "/.out.uniat-new-4194305";
  fs::create_directories(stale);
  WriteTextFile(stale + "/report.md", "half\n");
  EXPECT_EQ(ReadTextFile(target + "/report.md"), "one\n");
  WriteSet(target, "two\n");
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_EQ(ReadTextFile(target + "/report.md"), "two\n");
}

TEST(CheckOutputPath, RefusesAnInputItselfAHardLinkASymlinkAndTheFoldersAroundInputs) {
  ScopedTempDir tmp;
  const std::string project = tmp.path() + "/p/project.json";
  fs::create_directories(tmp.path() + "/p");
  fs::create_directories(tmp.path() + "/model");
  WriteTextFile(project, "{}\n");
  fs::create_hard_link(project, tmp.path() + "/hard.json");
  fs::create_symlink(project, tmp.path() + "/soft.json");
  const std::vector<std::string> inputs = {project, tmp.path() + "/model"};
  std::string error;
  EXPECT_FALSE(CheckOutputPath(project, inputs, &error));
  EXPECT_NE(error.find("is the input"), std::string::npos) << error;
  EXPECT_FALSE(CheckOutputPath(tmp.path() + "/hard.json", inputs, &error));
  EXPECT_FALSE(CheckOutputPath(tmp.path() + "/soft.json", inputs, &error));
  EXPECT_FALSE(CheckOutputPath(tmp.path() + "/p/../p/project.json", inputs, &error));
  EXPECT_FALSE(CheckOutputPath(tmp.path() + "/p", inputs, &error));
  EXPECT_NE(error.find("contains the input"), std::string::npos) << error;
  EXPECT_FALSE(CheckOutputPath(tmp.path(), inputs, &error));
  EXPECT_FALSE(CheckOutputPath(tmp.path() + "/model/sub/out", inputs, &error));
  EXPECT_NE(error.find("lies inside the input folder"), std::string::npos) << error;
  // Beside the inputs, or inside the folder of an input file: allowed.
  EXPECT_TRUE(CheckOutputPath(tmp.path() + "/p/adjusted", inputs, &error)) << error;
  EXPECT_TRUE(CheckOutputPath(tmp.path() + "/out", inputs, &error)) << error;
  EXPECT_TRUE(CheckOutputPath(tmp.path() + "/p/project.json.out", inputs, &error)) << error;
  EXPECT_TRUE(ReadTextFile(project) == "{}\n");
}

TEST(OutputSet, BeginRefusesATargetThatContainsAnInput) {
  ScopedTempDir tmp;
  WriteTextFile(tmp.path() + "/project.json", "{}\n");
  OutputSet set;
  std::string error;
  EXPECT_FALSE(set.Begin(tmp.path(), {tmp.path() + "/project.json"}, &error));
  EXPECT_NE(error.find("contains the input"), std::string::npos) << error;
}

}  // namespace
}  // namespace uniat::io
