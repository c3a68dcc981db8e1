// A plugin whose entry point fails (UNIAT_TEST_THROW: throws) after
// registering one model: the loader reports it and registers nothing.
#include <memory>
#include <stdexcept>
#include <string>

#include "models/plugin.h"

namespace {
bool Register(uniat::models::ModelRegistry* registry, std::string* error) {
  registry->AddCorrection(
      "test-partial", [] { return std::unique_ptr<uniat::models::ImageCorrection>(); }, error);
#ifdef UNIAT_TEST_THROW
  throw std::runtime_error("calibration file not found");
#else
  *error = "calibration file not found";
  return false;
#endif
}
}  // namespace

UNIAT_PLUGIN(Register)
