// Helmert U, the tilted object system (../shared/DESIGN.md "Helmert"):
//
//   x = x_T + m · R(Ω, Φ, Κ) · X̄,   R(Ω, Φ, Κ) = R_ω(Ω) R_φ(Φ) R_κ(Κ) as for images.
//
// In: X̄ in the user's (e.g. façade-aligned) system (m). Out: x cartesian (m).
// Affine, so U_XX ≡ 0 and a frame image through it stays exact with one segment.
// Inverse: X̄ = Rᵀ(x − x_T)/m (false for m = 0).
// Parameters (this order): xT yT zT (m), m (1), Omega Phi Kappa (rad).

#ifndef UNIAT_MODELS_HELMERT_TRANSFORM_H_
#define UNIAT_MODELS_HELMERT_TRANSFORM_H_

#include <memory>
#include <vector>

#include "models/model.h"
#include "models/scalar.h"
#include "models/rotation.h"

namespace uniat::models {

struct HelmertKernel {
  static constexpr const char* kName = "helmert";
  static constexpr const char* kDescription = "Helmert similarity (tilted object system)";
  static constexpr int kNumParams = 7;
  static constexpr bool kUsesEye = false;
  static constexpr bool kIsAffine = true;
  static std::vector<ParamInfo> Params();

  template <typename T>
  static bool Apply(const T* p, const T* /*eye*/, const T* Xbar, T* x) {
    T R[9];
    RotationFromOmegaPhiKappa(p[4], p[5], p[6], R);
    for (int i = 0; i < 3; ++i) {
      x[i] = p[i] + p[3] * (R[3 * i] * Xbar[0] + R[3 * i + 1] * Xbar[1] + R[3 * i + 2] * Xbar[2]);
    }
    return true;
  }
};

std::unique_ptr<ObjectTransform> MakeHelmertTransform();

}  // namespace uniat::models

#endif  // UNIAT_MODELS_HELMERT_TRANSFORM_H_
