// Brown radial + decentering distortion G (../shared/DESIGN.md "Brown
// distortion"), forward (ideal -> observed), evaluated at the ideal point:
//
//   x̄ = x' − x'_H, ȳ = y' − y'_H, r² = x̄² + ȳ²,
//   x'_k = x' + x̄(k1 r² + k2 r⁴ + k3 r⁶) + p1(r² + 2x̄²) + 2 p2 x̄ȳ
//   y'_k = y' + ȳ(k1 r² + k2 r⁴ + k3 r⁶) + p2(r² + 2ȳ²) + 2 p1 x̄ȳ
//
// In and out in camera units (mm or px). Parameters (this order):
// xp_H yp_H (camera units; the same names as the frame model's principal
// point, so a project ties them to it), k1 (iu⁻²), k2 (iu⁻⁴), k3 (iu⁻⁶),
// p1 p2 (iu⁻¹).

#ifndef UNIAT_MODELS_BROWN_CORRECTION_H_
#define UNIAT_MODELS_BROWN_CORRECTION_H_

#include <memory>
#include <vector>

#include "models/model.h"
#include "models/scalar.h"

namespace uniat::models {

struct BrownKernel {
  static constexpr const char* kName = "brown";
  static constexpr const char* kDescription = "Brown radial (k1 k2 k3) + decentering (p1 p2)";
  static constexpr int kNumParams = 7;
  static std::vector<ParamInfo> Params();

  template <typename T>
  static bool Apply(const T* p, const T* xp, T* xpk) {
    const T xb = xp[0] - p[0], yb = xp[1] - p[1];
    const T r2 = xb * xb + yb * yb;
    const T radial = r2 * (p[2] + r2 * (p[3] + r2 * p[4]));
    xpk[0] = xp[0] + xb * radial + p[5] * (r2 + Constant<T>(2.0) * xb * xb) + Constant<T>(2.0) * p[6] * xb * yb;
    xpk[1] = xp[1] + yb * radial + p[6] * (r2 + Constant<T>(2.0) * yb * yb) + Constant<T>(2.0) * p[5] * xb * yb;
    return true;
  }
};

// The Brown correction: analytic first derivatives, generated Hessian
// (tests compare it with GeneratedCorrection<BrownKernel>).
std::unique_ptr<ImageCorrection> MakeBrownCorrection();

}  // namespace uniat::models

#endif  // UNIAT_MODELS_BROWN_CORRECTION_H_
