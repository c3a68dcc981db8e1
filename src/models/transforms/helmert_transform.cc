#include "models/transforms/helmert_transform.h"

#include <cmath>

#include "models/generated_model.h"

namespace uniat::models {
namespace {

class HelmertTransform final : public GeneratedTransform<HelmertKernel> {
 public:
  bool Inverse(const double* params, const double* /*eye*/, const Eigen::Vector3d& x,
               Eigen::Vector3d* Xbar) const override {
    const double m = params[3];
    if (!(m != 0.0) || !std::isfinite(m)) return false;
    double R[9];
    RotationFromOmegaPhiKappa(params[4], params[5], params[6], R);
    const Eigen::Vector3d dx = x - Eigen::Vector3d(params[0], params[1], params[2]);
    for (int i = 0; i < 3; ++i) {
      (*Xbar)[i] = (R[i] * dx[0] + R[3 + i] * dx[1] + R[6 + i] * dx[2]) / m;  // Rᵀ(x − x_T)/m
    }
    return true;
  }
};

}  // namespace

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
  return std::make_unique<HelmertTransform>();
}

}  // namespace uniat::models
