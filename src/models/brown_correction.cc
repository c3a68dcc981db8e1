#include "models/brown_correction.h"

#include "models/generated_model.h"

namespace uniat::models {

std::vector<ParamInfo> BrownKernel::Params() {
  return {
      {"xp_H", "iu", 0.0, false, "distortion centre x (the principal point)"},
      {"yp_H", "iu", 0.0, false, "distortion centre y (the principal point)"},
      {"k1", "iu^-2", 0.0, false, "radial r^3 coefficient"},
      {"k2", "iu^-4", 0.0, false, "radial r^5 coefficient"},
      {"k3", "iu^-6", 0.0, false, "radial r^7 coefficient"},
      {"p1", "iu^-1", 0.0, false, "decentering p1"},
      {"p2", "iu^-1", 0.0, false, "decentering p2"},
  };
}

std::unique_ptr<ImageCorrection> MakeBrownCorrection() {
  return std::make_unique<GeneratedCorrection<BrownKernel>>();
}

}  // namespace uniat::models
