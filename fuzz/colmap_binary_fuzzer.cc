// libFuzzer target: COLMAP binary models (io::ReadColmapBinary). The input is
// the three files of the folder, cameras.bin, images.bin and points3D.bin, in
// this order, separated by the bytes "\n=====\n" (kSeparator, in
// fuzz/dict/colmap_binary.dict); parts that are missing are empty files.

#include <algorithm>
#include <exception>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "io/colmap_binary.h"

namespace {
const char kSeparator[] = "\n=====\n";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const uniat::fuzz::ScratchDir dir("colmap_binary");  // removed at exit
  const char* const names[3] = {"cameras.bin", "images.bin", "points3D.bin"};
  uniat::fuzz::WriteParts(dir, uniat::fuzz::AsString(data, size), kSeparator, names);
  try {
    std::vector<std::string> names_read;
    uniat::io::ReadColmapBinary(dir.path(), &names_read);
  } catch (const std::exception& e) {
    return uniat::fuzz::Refused(e);
  }
  return 0;
}
