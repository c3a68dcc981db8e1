#include "models/curvature_refraction_transform.h"

#include "models/generated_model.h"

namespace uniat::models {

std::vector<ParamInfo> CurvatureRefractionKernel::Params() {
  return {
      {"xA", "m", 0.0, false, "tangent point x_A"},
      {"yA", "m", 0.0, false, "tangent point y_A"},
      {"R", "m", 6371000.0, false, "sphere radius (Gaussian radius of curvature at A)"},
      {"k", "1", 0.0, false, "refraction constant"},
  };
}

std::unique_ptr<ObjectTransform> MakeCurvatureRefractionTransform() {
  return std::make_unique<GeneratedTransform<CurvatureRefractionKernel>>();
}

}  // namespace uniat::models
