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
  const std::string input = uniat::fuzz::AsString(data, size);
  const char* const names[3] = {"cameras.txt", "images.txt", "points3D.txt"};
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
    uniat::io::ReadColmap(dir.path(), &names_read);
  } catch (const std::exception& e) {
    return uniat::fuzz::Refused(e);
  }
  return 0;
}
