// A plugin whose second model takes a built-in name ("frame"): the loader
// must refuse it and register neither model (the first, "test-new", too).
#include <memory>
#include <string>

#include "models/plugin.h"

namespace {
bool Register(uniat::models::ModelRegistry* registry, std::string* error) {
  // Factories that are never called: only the names matter here.
  return registry->AddCorrection(
             "test-new", [] { return std::unique_ptr<uniat::models::ImageCorrection>(); },
             error) &&
         registry->AddTakingModel(
             "frame", [] { return std::unique_ptr<uniat::models::TakingModel>(); }, error);
}
}  // namespace

UNIAT_PLUGIN(Register)
