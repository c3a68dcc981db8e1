// libFuzzer target: one table of a project (io::ReadProject), chosen at
// compile time by UNIAT_FUZZ_TABLE: images, points, observations, control,
// gnss, priors or attitude. The input replaces that table of the small block
// in fuzz/base (3 frame images of data/synthetic/frame-block); the rest of the
// block stays valid, so the rows reach every check behind the tokenizer
// (ids, duplicates, σ, priors against the freedom, the block's summary).

#include <exception>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz_util.h"
#include "io/project.h"

#ifndef UNIAT_FUZZ_TABLE
#error "UNIAT_FUZZ_TABLE must name the table (images, points, ...)"
#endif

namespace {

const char* const kTable = UNIAT_FUZZ_TABLE;

// Made once per process, a function-local static (removed at exit).
const uniat::fuzz::ScratchDir& Scratch() {
  struct Setup {
    Setup() {
      dir.CopyFilesOf(UNIAT_FUZZ_BASE_DIR);
      // The base project names images, points, observations and control; the
      // optional tables are added for their own target only (a GNSS row and
      // a centre prior on the same image would refuse each other).
      nlohmann::json project =
          nlohmann::json::parse(uniat::fuzz::ReadFile(dir.File("project.json")));
      project[kTable] = std::string(kTable) + ".txt";
      uniat::fuzz::WriteFile(dir.File("project.json"), project.dump(2));
    }
    uniat::fuzz::ScratchDir dir{std::string("table-") + kTable};
  };
  static const Setup setup;
  return setup.dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const uniat::fuzz::ScratchDir& dir = Scratch();
  uniat::fuzz::WriteFile(dir.File(std::string(kTable) + ".txt"), data, size);
  try {
    uniat::io::ReadProject(dir.File("project.json"));
  } catch (const std::exception& e) {
    return uniat::fuzz::Refused(e);
  }
  return 0;
}
