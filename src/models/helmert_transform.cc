#include "models/helmert_transform.h"

#include "models/generated_model.h"

namespace uniat::models {

std::vector<ParamInfo> HelmertKernel::Params() {
  return {
      {"xT", "m", 0.0, true, "translation x"},
      {"yT", "m", 0.0, true, "translation y"},
      {"zT", "m", 0.0, true, "translation z"},
      {"m", "1", 1.0, true, "scale"},
      {"Omega", "rad", 0.0, true, "rotation Ω"},
      {"Phi", "rad", 0.0, true, "rotation Φ"},
      {"Kappa", "rad", 0.0, true, "rotation Κ"},
  };
}

std::unique_ptr<ObjectTransform> MakeHelmertTransform() {
  return std::make_unique<GeneratedTransform<HelmertKernel>>();
}

}  // namespace uniat::models
