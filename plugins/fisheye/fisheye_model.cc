// A uniat plugin: the fisheye camera with the equidistant projection
//
//   d = Rᵀ(x − X0)                      the ray in the image system (R maps
//                                       image vectors to object, as "frame")
//   θ = atan2(ρ, −d3),  ρ = √(d1² + d2²)  angle between the ray and the
//                                       optical axis −z'
//   r = c·θ                             radial image distance (camera units)
//   x' = x'_H + c·θ·d1/ρ,   y' = y'_H + c·θ·d2/ρ
//
// Parameters (this order): X0 Y0 Z0 (m), qw qx qy qz (quaternion of
// R_object_from_image) per image; c, xp_H, yp_H (camera units) per camera.
// Not a ratio (kHasRatio false): the universal form is its second-order
// Taylor form, the segment tables split where it needs more. Defined for
// θ < π (undefined only on the backward axis, θ = π).
//
// Written as ONE templated kernel: uniat generates its value, Jacobians and
// second derivatives (models/generated_model.h).

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "models/generated_model.h"
#include "models/plugin.h"
#include "models/rotation.h"
#include "models/scalar.h"

namespace {

using uniat::models::Constant;
using uniat::models::ParamInfo;
using uniat::models::ParamScope;

struct FisheyeKernel {
  static constexpr const char* kName = "fisheye";
  static constexpr const char* kDescription = "fisheye camera, equidistant projection r = c*theta";
  static constexpr int kNumParams = 10;
  static constexpr bool kHasRatio = false;
  enum Param { kX0 = 0, kY0, kZ0, kQw, kQx, kQy, kQz, kC, kXpH, kYpH };

  static std::vector<ParamInfo> Params() {
    return {
        {"X0", "m", 0.0, true, "projection centre X"},
        {"Y0", "m", 0.0, true, "projection centre Y"},
        {"Z0", "m", 0.0, true, "projection centre Z"},
        {"qw", "1", 1.0, true, "quaternion of R_object_from_image, w"},
        {"qx", "1", 0.0, true, "quaternion of R_object_from_image, x"},
        {"qy", "1", 0.0, true, "quaternion of R_object_from_image, y"},
        {"qz", "1", 0.0, true, "quaternion of R_object_from_image, z"},
        {"c", "iu", 1.0, false, "fisheye constant c = r/theta (camera units per rad)",
         ParamScope::kCamera},
        {"xp_H", "iu", 0.0, false, "principal point x'_H (camera units)", ParamScope::kCamera},
        {"yp_H", "iu", 0.0, false, "principal point y'_H (camera units)", ParamScope::kCamera},
    };
  }

  // d = Rᵀ(x − X0).
  template <typename T>
  static void ImageVector(const T* p, const T* x, T* d) {
    T R[9];
    uniat::models::RotationFromQuaternion(p + kQw, R);
    const T dX = x[0] - p[kX0], dY = x[1] - p[kY0], dZ = x[2] - p[kZ0];
    d[0] = R[0] * dX + R[3] * dY + R[6] * dZ;
    d[1] = R[1] * dX + R[4] * dY + R[7] * dZ;
    d[2] = R[2] * dX + R[5] * dY + R[8] * dZ;
  }

  template <typename T>
  static bool Project(const T* p, const T* x, T* xp) {
    T d[3];
    ImageVector(p, x, d);
    const T rho2 = d[0] * d[0] + d[1] * d[1];
    const T z = -d[2];  // along the optical axis
    T theta_over_rho;
    if (z > Constant<T>(0.0) && rho2 < Constant<T>(1e-4) * z * z) {
      // Near the axis θ/ρ = atan(t)/(t·z), t² = s = ρ²/z²: its series keeps
      // the derivatives finite at ρ = 0 (truncation s⁴/9 < 1e-16).
      const T s = rho2 / (z * z);
      theta_over_rho = (Constant<T>(1.0) - s / Constant<T>(3.0) + s * s / Constant<T>(5.0) -
                        s * s * s / Constant<T>(7.0)) / z;
    } else {
      // On the backward axis (θ = π, to rounding) the direction is undefined.
      if (!(rho2 > Constant<T>(1e-18) * z * z)) return false;
      using std::atan2;
      using std::sqrt;
      const T rho = sqrt(rho2);
      theta_over_rho = atan2(rho, z) / rho;
    }
    xp[0] = p[kXpH] + p[kC] * theta_over_rho * d[0];
    xp[1] = p[kYpH] + p[kC] * theta_over_rho * d[1];
    return true;
  }

  template <typename T>
  static bool ProjectionCentre(const T* p, T* eye) {
    eye[0] = p[kX0];
    eye[1] = p[kY0];
    eye[2] = p[kZ0];
    return true;
  }
};

// The generated model, with the domain checks a kernel cannot express.
class FisheyeModel final : public uniat::models::GeneratedTakingModel<FisheyeKernel> {
 public:
  // c > 0 and a non-zero quaternion.
  bool CheckParams(const double* p, std::string* error) const override {
    if (!(p[FisheyeKernel::kC] > 0.0)) {
      *error = "fisheye constant c must be > 0, got " + std::to_string(p[FisheyeKernel::kC]);
      return false;
    }
    const double n2 = p[3] * p[3] + p[4] * p[4] + p[5] * p[5] + p[6] * p[6];
    if (!(n2 > 0.0)) {
      *error = "the rotation quaternion must not be zero";
      return false;
    }
    return true;
  }
  // Within 170° of the optical axis (the projection folds over at 180°).
  bool InFront(const double* p, const Eigen::Vector3d& x) const override {
    double d[3];
    FisheyeKernel::ImageVector(p, x.data(), d);
    return std::atan2(std::hypot(d[0], d[1]), -d[2]) < 170.0 * M_PI / 180.0;
  }
};

bool RegisterFisheye(uniat::models::ModelRegistry* registry, std::string* error) {
  return registry->AddTakingModel(
      FisheyeKernel::kName, [] { return std::make_unique<FisheyeModel>(); }, error);
}

}  // namespace

UNIAT_PLUGIN(RegisterFisheye)
