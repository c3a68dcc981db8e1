// Backward ("photogrammetric") Brown distortion, as PhotoModeler and DBAT's
// camera models 1–5 use it (Brown 1971, "Close-range camera calibration";
// Börlin & Grussenmeyer, DBAT): an observation-side correction
// (ImageCorrection::corrects_observation). The distortion is evaluated at
// the OBSERVED point and removes itself from it:
//
//   x̄ = x'_k − x'_H,   ȳ = y'_k − y'_H            (observed, from the principal point)
//   a = ((1 + aspect)·x̄ + skew·ȳ,  ȳ)              (affinity of the pixel frame)
//   r² = a_x² + a_y²
//   x'_c = x'_H + a_x + a_x(k1 r² + k2 r⁴ + k3 r⁶) + p1(r² + 2a_x²) + 2 p2 a_x a_y
//   y'_c = y'_H + a_y + a_y(k1 r² + k2 r⁴ + k3 r⁶) + p2(r² + 2a_y²) + 2 p1 a_x a_y
//
// and the residual is x'_c − x' with x' the ideal point (DESIGN.md "Frame
// collinearity"). With aspect = skew = 0 this is DBAT's model 2 (and
// PhotoModeler's lens model); with aspect free, DBAT's model 3 (the affinity
// [1 + aspect, skew; 0, 1] acts before the distortion). The radial and
// decentering terms are those of the forward `brown` (DESIGN.md "Brown
// distortion") with x' replaced by a.
//
// In and out in camera units (mm or px; y' up). Parameters (this order):
// xp_H yp_H (camera units; tied to the frame's principal point by name),
// k1 (iu⁻²), k2 (iu⁻⁴), k3 (iu⁻⁶), p1 p2 (iu⁻¹), aspect, skew (1). All
// default 0 and fixed. Object -> image (Apply) inverts B by Newton to
// 1e-10 camera units (observation_correction.h).

#ifndef UNIAT_MODELS_CORRECTIONS_BROWN_BACKWARD_CORRECTION_H_
#define UNIAT_MODELS_CORRECTIONS_BROWN_BACKWARD_CORRECTION_H_

#include <memory>
#include <vector>

#include "models/model.h"
#include "models/scalar.h"

namespace uniat::models {

// B(x'_k) as one templated kernel (the generated reference).
struct BrownBackwardKernel {
  static constexpr const char* kName = "brown-backward";
  static constexpr const char* kDescription =
      "backward (photogrammetric) Brown k1 k2 k3 p1 p2 + aspect, skew: corrects the observation";
  static constexpr int kNumParams = 9;
  static std::vector<ParamInfo> Params();

  template <typename T>
  static bool Apply(const T* p, const T* xk, T* xc) {
    const T xb = xk[0] - p[0], yb = xk[1] - p[1];
    const T ax = (Constant<T>(1.0) + p[7]) * xb + p[8] * yb, ay = yb;
    const T r2 = ax * ax + ay * ay;
    const T radial = r2 * (p[2] + r2 * (p[3] + r2 * p[4]));
    const T two(Constant<T>(2.0));
    xc[0] = p[0] + ax + ax * radial + p[5] * (r2 + two * ax * ax) + two * p[6] * ax * ay;
    xc[1] = p[1] + ay + ay * radial + p[6] * (r2 + two * ay * ay) + two * p[5] * ax * ay;
    return true;
  }
};

// The correction: B with analytic first derivatives and a generated
// Hessian; its inverse by Newton.
std::unique_ptr<ImageCorrection> MakeBrownBackwardCorrection();
// The same with B's derivatives all generated (the tests' reference).
std::unique_ptr<ImageCorrection> MakeGeneratedBrownBackwardCorrection();

}  // namespace uniat::models

#endif  // UNIAT_MODELS_CORRECTIONS_BROWN_BACKWARD_CORRECTION_H_
