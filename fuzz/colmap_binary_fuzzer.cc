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
  const std::string input = uniat::fuzz::AsString(data, size);
  const char* const names[3] = {"cameras.bin", "images.bin", "points3D.bin"};
  size_t begin = 0;
  for (int k = 0; k < 3; ++k) {
    size_t end = k < 2 ? input.find(kSeparator, begin) : std::string::npos;
    if (end == std::string::npos) end = input.size();
    const size_t from = std::min(begin, input.size());
    uniat::fuzz::WriteFile(dir.File(names[k]), input.substr(from, end - from));
    begin = end + sizeof(kSeparator) - 1;
  }
  try {
    std::vector<std::string> names_read;
    uniat::io::ReadColmapBinary(dir.path(), &names_read);
  } catch (const std::exception& e) {
    return uniat::fuzz::Refused(e);
  }
  return 0;
}
