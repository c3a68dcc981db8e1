// Earth curvature and atmospheric refraction U, the paper's section 4.2
// (../shared/DESIGN.md "Earth curvature and refraction"):
//
//   x = X,  y = Y,
//   z = Z − ((X − x_A)² + (Y − y_A)²)/(2R)
//         + (1 + ((X − X0)² + (Y − Y0)²)/(Z − Z0)²) · (Z − Z0) · k
//
// with tangent point A = (x_A, y_A), sphere radius R (m), refraction
// constant k (1) and the image's projection centre X0 (the viewpoint `eye`,
// so this U is one per image). In: X̄ = (X, Y, Z) map-like system (m).
// Out: x cartesian (m) in which the collinearity holds. Undefined at Z = Z0.
// Parameters (this order): xA yA (m), R (m), k (1).

#ifndef UNIAT_MODELS_CURVATURE_REFRACTION_TRANSFORM_H_
#define UNIAT_MODELS_CURVATURE_REFRACTION_TRANSFORM_H_

#include <memory>
#include <vector>

#include "models/model.h"
#include "models/scalar.h"

namespace uniat::models {

struct CurvatureRefractionKernel {
  static constexpr const char* kName = "curvature-refraction";
  static constexpr const char* kDescription =
      "earth curvature + refraction (Mark & Bauer sec. 4.2)";
  static constexpr int kNumParams = 4;
  static constexpr bool kUsesEye = true;
  static constexpr bool kIsAffine = false;
  static std::vector<ParamInfo> Params();

  template <typename T>
  static bool Apply(const T* p, const T* eye, const T* Xbar, T* x) {
    const T dZ = Xbar[2] - eye[2];
    if (dZ == Constant<T>(0.0)) return false;
    const T ax = Xbar[0] - p[0], ay = Xbar[1] - p[1];
    const T ex = Xbar[0] - eye[0], ey = Xbar[1] - eye[1];
    x[0] = Xbar[0];
    x[1] = Xbar[1];
    x[2] = Xbar[2] - (ax * ax + ay * ay) / (Constant<T>(2.0) * p[2]) +
           (Constant<T>(1.0) + (ex * ex + ey * ey) / (dZ * dZ)) * dZ * p[3];
    return true;
  }
};

std::unique_ptr<ObjectTransform> MakeCurvatureRefractionTransform();

}  // namespace uniat::models

#endif  // UNIAT_MODELS_CURVATURE_REFRACTION_TRANSFORM_H_
