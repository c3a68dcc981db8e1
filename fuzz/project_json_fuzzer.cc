// libFuzzer target: the project file (io::ParseProject). The input is the
// JSON text of project.json in a scratch folder that also holds the small
// block of fuzz/base (images.txt, points.txt, observations.txt, control.txt,
// gnss.txt, priors.txt, attitude.txt), so that inputs naming those tables
// reach the table readers and the checks behind them.

#include <exception>

#include "fuzz_util.h"
#include "io/project.h"

namespace {

// Made once per process, a function-local static (removed at exit).
const uniat::fuzz::ScratchDir& Scratch() {
  struct Setup {
    Setup() { dir.CopyFilesOf(UNIAT_FUZZ_BASE_DIR); }
    uniat::fuzz::ScratchDir dir{"project-json"};
  };
  static const Setup setup;
  return setup.dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    uniat::io::ParseProject(uniat::fuzz::AsString(data, size), Scratch().File("project.json"));
  } catch (const std::exception& e) {
    return uniat::fuzz::Refused(e);
  }
  return 0;
}
