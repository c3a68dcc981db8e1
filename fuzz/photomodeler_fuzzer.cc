// libFuzzer target: PhotoModeler projects in DBAT's export layout
// (io::ReadPhotoModeler), the input as the export file (no control file).

#include <exception>

#include "fuzz_util.h"
#include "io/photomodeler.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const uniat::fuzz::ScratchDir dir("photomodeler");  // removed at exit
  const std::string path = dir.File("export.txt");
  uniat::fuzz::WriteFile(path, data, size);
  try {
    uniat::io::ReadPhotoModeler(path);
  } catch (const std::exception& e) {
    return uniat::fuzz::Refused(e);
  }
  return 0;
}
