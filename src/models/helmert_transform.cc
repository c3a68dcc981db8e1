#include "models/helmert_transform.h"

#include "models/generated_model.h"

namespace uniat::models {

std::vector<ParamInfo> HelmertKernel::Params() {
  return {
      {"xT", "m", 0.0, false, "translation x"},
      {"yT", "m", 0.0, false, "translation y"},
      {"zT", "m", 0.0, false, "translation z"},
      {"m", "1", 1.0, false, "scale"},
      {"Omega", "rad", 0.0, false, "rotation Ω"},
      {"Phi", "rad", 0.0, false, "rotation Φ"},
      {"Kappa", "rad", 0.0, false, "rotation Κ"},
  };
}

std::unique_ptr<ObjectTransform> MakeHelmertTransform() {
  return std::make_unique<GeneratedTransform<HelmertKernel>>();
}

}  // namespace uniat::models
