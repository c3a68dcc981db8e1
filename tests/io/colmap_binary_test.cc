// COLMAP binary models (colmap_binary.h): the text model of
// tests/data/colmap/model written by pycolmap as cameras.bin, images.bin,
// points3D.bin (tests/data/colmap/model_bin, generate_binary.py) reads as
// the same block as the text route; binary ↔ text transcoding is exact;
// malformed files give file:offset errors and never allocate beyond the
// file's bytes.

#include "io/colmap_binary.h"

#include <cstdint>
#include <cstring>
#include <filesystem>

#include <gtest/gtest.h>

#include "io/colmap.h"
#include "io/read_error.h"
#include "io_test_util.h"

namespace uniat::io {
namespace {

namespace fs = std::filesystem;
using testing::ReadErrorAt;
using testing::ReadTextFile;
using testing::ScopedTempDir;
using testing::WriteTextFile;

std::string Text() { return std::string(UNIAT_TEST_DATA_DIR) + "/colmap/model"; }
std::string Pycolmap() { return std::string(UNIAT_TEST_DATA_DIR) + "/colmap/model_bin"; }

std::string Bytes(const std::string& path) { return ReadTextFile(path); }

void ExpectSameBlock(const Project& a, const Project& b) {
  ASSERT_EQ(a.block.cameras.size(), b.block.cameras.size());
  ASSERT_EQ(a.block.images.size(), b.block.images.size());
  ASSERT_EQ(a.block.points.size(), b.block.points.size());
  ASSERT_EQ(a.block.observations.size(), b.block.observations.size());
  for (size_t j = 0; j < a.block.images.size(); ++j) {
    EXPECT_EQ(a.block.images[j].id, b.block.images[j].id);
    EXPECT_EQ(a.block.images[j].chain.F().params, b.block.images[j].chain.F().params);
    ASSERT_EQ(a.block.images[j].chain.G().size(), b.block.images[j].chain.G().size());
    for (size_t g = 0; g < a.block.images[j].chain.G().size(); ++g) {
      EXPECT_EQ(a.block.images[j].chain.G()[g].params, b.block.images[j].chain.G()[g].params);
    }
  }
  for (size_t i = 0; i < a.block.points.size(); ++i) {
    EXPECT_EQ(a.block.points[i].id, b.block.points[i].id);
    EXPECT_EQ(a.block.points[i].Xbar, b.block.points[i].Xbar);
  }
  for (size_t k = 0; k < a.block.observations.size(); ++k) {
    EXPECT_EQ(a.block.observations[k].xp, b.block.observations[k].xp);
    EXPECT_EQ(a.block.observations[k].point, b.block.observations[k].point);
  }
}

TEST(ColmapBinary, PycolmapModelReadsAsTheTextModel) {
  std::vector<std::string> names_bin, names_text;
  const Project bin = ReadColmapBinary(Pycolmap(), &names_bin);
  const Project text = ReadColmap(Text(), &names_text);
  ExpectSameBlock(bin, text);
  EXPECT_EQ(names_bin, names_text);
  EXPECT_EQ(bin.input_files[1], Pycolmap() + "/images.bin");
}

TEST(ColmapBinary, BinaryToTextToBinaryIsBitExact) {
  ScopedTempDir dir;
  ColmapBinaryToText(Pycolmap(), dir.File("text"));
  ColmapTextToBinary(dir.File("text"), dir.File("bin"));
  for (const char* f : {"cameras.bin", "images.bin", "points3D.bin"}) {
    EXPECT_EQ(Bytes(dir.File("bin") + "/" + f), Bytes(Pycolmap() + "/" + f)) << f;
  }
  // And text (as transcoded) → binary → text: the same text.
  ColmapBinaryToText(dir.File("bin"), dir.File("text2"));
  for (const char* f : {"cameras.txt", "images.txt", "points3D.txt"}) {
    EXPECT_EQ(Bytes(dir.File("text2") + "/" + f), Bytes(dir.File("text") + "/" + f)) << f;
  }
  // The transcoded text reads as the same block.
  ExpectSameBlock(ReadColmap(dir.File("text")), ReadColmap(Text()));
}

TEST(ColmapBinary, WriteThenReadGivesTheBlock) {
  ScopedTempDir dir;
  const Project text = ReadColmap(Text());
  WriteColmapBinary(dir.File("out"), text.block);
  const Project back = ReadColmapBinary(dir.File("out"));
  ScopedTempDir dir2;
  WriteColmap(dir2.File("out"), text.block);
  ExpectSameBlock(back, ReadColmap(dir2.File("out")));
}

// A copy of the pycolmap model with one file replaced.
class BadBinary : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* f : {"cameras.bin", "images.bin", "points3D.bin"}) {
      fs::copy_file(Pycolmap() + "/" + f, dir_.File(f));
    }
  }
  ::testing::AssertionResult FailsAt(const char* file, const std::string& bytes, int offset,
                                     const std::string& part) {
    for (const char* f : {"cameras.bin", "images.bin", "points3D.bin"}) {
      WriteTextFile(dir_.File(f), Original(f));
    }
    WriteTextFile(dir_.File(file), bytes);
    return ReadErrorAt([&] { ReadColmapBinary(dir_.path()); }, dir_.File(file), offset, part);
  }
  std::string Original(const char* file) { return Bytes(Pycolmap() + "/" + file); }
  ScopedTempDir dir_;
};

TEST_F(BadBinary, TruncatedFilesNameTheRecordOffset) {
  const std::string cams = Original("cameras.bin");
  // An 8-byte count, then camera 1 (OPENCV: 24 + 8·8 bytes) at offset 8 and
  // camera 2 (PINHOLE) at 96.
  EXPECT_TRUE(FailsAt("cameras.bin", cams.substr(0, 4), 0, "offset 0: truncated"));
  EXPECT_TRUE(FailsAt("cameras.bin", cams.substr(0, 8 + 30), 0,
                      "offset 0: the number of cameras 3 cannot fit in the 30 bytes left"));
  EXPECT_TRUE(FailsAt("cameras.bin", cams.substr(0, 96 + 24 + 10), 96,
                      "truncated: the file ends inside PARAMS"));
  const std::string images = Original("images.bin");
  // The last image (9): its POINTS2D count at 731 is cut (5 of its 8 bytes).
  EXPECT_TRUE(FailsAt("images.bin", images.substr(0, 731 + 5), 731,
                      "truncated: the file ends inside the number of POINTS2D"));
  const std::string points = Original("points3D.bin");
  EXPECT_TRUE(FailsAt("points3D.bin", points + "x", static_cast<int>(points.size()),
                      "1 bytes after the last record"));
}

TEST_F(BadBinary, UnknownModelIdAndUnsupportedModel) {
  std::string cams = Original("cameras.bin");
  const int32_t unknown = 99;
  std::memcpy(&cams[8 + 4], &unknown, 4);
  EXPECT_TRUE(FailsAt("cameras.bin", cams, 8, "unknown camera model id 99"));
  // FULL_OPENCV (id 6, 12 parameters) is a COLMAP model that is not frame +
  // Brown: the text reader's refusal, at the camera's record.
  std::string full;
  const uint64_t one = 1;
  const uint32_t id = 1;
  const int32_t model = 6;
  const uint64_t w = 100, h = 80;
  full.append(reinterpret_cast<const char*>(&one), 8);
  full.append(reinterpret_cast<const char*>(&id), 4);
  full.append(reinterpret_cast<const char*>(&model), 4);
  full.append(reinterpret_cast<const char*>(&w), 8);
  full.append(reinterpret_cast<const char*>(&h), 8);
  for (int k = 0; k < 12; ++k) {
    const double p = k < 1 ? 100.0 : 0.0;
    full.append(reinterpret_cast<const char*>(&p), 8);
  }
  EXPECT_TRUE(FailsAt("cameras.bin", full, 8, "camera model FULL_OPENCV does not map onto frame + Brown"));
}

TEST_F(BadBinary, CountsBeyondTheFileAreRefusedBeforeAllocating) {
  std::string images = Original("images.bin");
  const uint64_t huge = uint64_t{1} << 60;
  std::memcpy(&images[0], &huge, 8);
  EXPECT_TRUE(FailsAt("images.bin", images, 0, "cannot fit in the"));
  std::string points = Original("points3D.bin");
  // The first point's track length (after id 8, X Y Z 24, R G B 3, ERROR 8).
  std::memcpy(&points[8 + 8 + 24 + 3 + 8], &huge, 8);
  EXPECT_TRUE(FailsAt("points3D.bin", points, 8, "the track length"));
}

}  // namespace
}  // namespace uniat::io
