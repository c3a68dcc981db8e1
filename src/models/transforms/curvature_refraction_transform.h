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

// With the block's defaults (ObjectTransform::SetBlockDefaults): the
// tangent point at the block centre, R the Gaussian radius of curvature at
// its latitude (known when the project names a reference map grid), and
// k = −K(H, h) of the ARDC standard atmosphere (Bertram; Manual of
// Photogrammetry), H the mean height of the projection centres, h the
// centre's height, both above sea level:
//   K = [2410·H/(H² − 6H + 250) − 2410·h²/((h² − 6h + 250)·H)]·1e-6  (H, h in km).
// The sign: refraction displaces image points radially outward by
// K·(r + r³/c²), so the point in x on the straight ray lies ABOVE the true
// one by K·|Z − Z0|·(1 + tan²θ); the formula as written adds
// (1 + tan²θ)·(Z − Z0)·k with Z − Z0 < 0, hence k = −K.
std::unique_ptr<ObjectTransform> MakeCurvatureRefractionTransform();

// K of the ARDC standard atmosphere (1) for a camera at camera_height_m over
// terrain at terrain_height_m (both above sea level); NaN unless the camera
// is above the terrain and above sea level.
double StandardAtmosphereRefractionK(double camera_height_m, double terrain_height_m);

}  // namespace uniat::models

#endif  // UNIAT_MODELS_CURVATURE_REFRACTION_TRANSFORM_H_
