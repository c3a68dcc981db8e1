#include "models/transforms/curvature_refraction_transform.h"

#include <cmath>

#include "models/generated_model.h"
#include "models/transforms/map_projection_transform.h"

namespace uniat::models {

double StandardAtmosphereRefractionK(double camera_height_m, double terrain_height_m) {
  const double H = camera_height_m / 1000.0, h = terrain_height_m / 1000.0;  // km
  if (!(H > h) || !(H > 0.0)) return std::nan("");
  const double K_urad = 2410.0 * H / (H * H - 6.0 * H + 250.0) -
                        2410.0 * h * h / ((h * h - 6.0 * h + 250.0) * H);
  return 1e-6 * K_urad;
}

namespace {

class CurvatureRefractionTransform final
    : public GeneratedTransform<CurvatureRefractionKernel> {
 public:
  using ObjectTransform::SetBlockDefaults;
  // xA, yA: the block centre; R: the Gaussian radius of curvature at its
  // latitude (when a map grid gives it); k: −K of the ARDC standard
  // atmosphere for the mean flying height over the centre's height.
  void SetBlockDefaults(const BlockSummary& block, const std::vector<bool>& given,
                        double* params) const override {
    if (!given[0]) params[0] = block.Xbar_centre[0];
    if (!given[1]) params[1] = block.Xbar_centre[1];
    if (!given[2] && std::isfinite(block.latitude_rad)) {
      params[2] = GaussianRadiusOfCurvature(block.latitude_rad);
    }
    if (!given[3] && std::isfinite(block.mean_centre_height)) {
      const double K = StandardAtmosphereRefractionK(block.mean_centre_height, block.Xbar_centre[2]);
      if (std::isfinite(K)) params[3] = -K;
    }
  }
};

}  // namespace

std::vector<ParamInfo> CurvatureRefractionKernel::Params() {
  return {
      {"xA", "m", 0.0, false, "tangent point x_A (default: the block centre)"},
      {"yA", "m", 0.0, false, "tangent point y_A (default: the block centre)"},
      {"R", "m", 6371000.0, false,
       "sphere radius (default: the Gaussian radius at the block's latitude if a reference grid "
       "gives it, else 6371 km)"},
      {"k", "1", 0.0, false,
       "refraction constant (default: -K of the ARDC standard atmosphere for the mean flying "
       "height)"},
  };
}

std::unique_ptr<ObjectTransform> MakeCurvatureRefractionTransform() {
  return std::make_unique<CurvatureRefractionTransform>();
}

}  // namespace uniat::models
