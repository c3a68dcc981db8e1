// libFuzzer target: BAL problems (io::ReadBal), the input as the file.

#include <exception>

#include "fuzz_util.h"
#include "io/bal.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const uniat::fuzz::ScratchDir dir("bal");  // removed at exit
  const std::string path = dir.File("problem.txt");
  uniat::fuzz::WriteFile(path, data, size);
  try {
    uniat::io::ReadBal(path);
  } catch (const std::exception& e) {
    return uniat::fuzz::Refused(e);
  }
  return 0;
}
