// libFuzzer target: COLMAP text models (io::ReadColmap). The input is the
// three files of the folder, cameras.txt, images.txt and points3D.txt, in
// this order, separated by a line "=====" (kSeparator); parts that are
// missing are empty files. fuzz/colmap.dict holds the separator, so the
// mutator can move parts around.

#include <algorithm>
#include <exception>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "io/colmap.h"

namespace {
const char kSeparator[] = "\n=====\n";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const uniat::fuzz::ScratchDir dir("colmap");  // removed at exit
  const char* const names[3] = {"cameras.txt", "images.txt", "points3D.txt"};
  uniat::fuzz::WriteParts(dir, uniat::fuzz::AsString(data, size), kSeparator, names);
  try {
    std::vector<std::string> names_read;
    uniat::io::ReadColmap(dir.path(), &names_read);
  } catch (const std::exception& e) {
    return uniat::fuzz::Refused(e);
  }
  return 0;
}
