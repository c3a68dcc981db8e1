// Frame central perspective F (../shared/DESIGN.md "Frame collinearity"):
//
//   d = R_object_from_imageᵀ (x − X0),  ξ = d3,
//   x' = x'_H − c·d1/ξ,   y' = y'_H − c·d2/ξ,
//
// i.e. x' = x'_H − c (r11ΔX + r21ΔY + r31ΔZ)/(r13ΔX + r23ΔY + r33ΔZ), etc.
//
// In: x, cartesian object point (m). Out: x' (camera units, mm or px;
// x' right, y' up, the camera looks along −z', so ξ < 0 in front of it).
// Exact; the universal form reproduces it with one segment and R = 0.
//
// Parameters (this order): X0 Y0 Z0 (m) projection centre; qw qx qy qz the
// quaternion of R_object_from_image (Ceres order; |q| = 1 kept by
// ceres::QuaternionManifold, R(q) divides by |q|² so the Jacobian along q is
// zero); c, xp_H, yp_H (camera units) interior orientation.
//
// Undefined only at ξ = 0 (the point in the camera's principal plane).
// Whether a point behind the camera (ξ > 0) is an error is the adjustment's
// policy, not the model's.

#ifndef UNIAT_MODELS_FRAME_MODEL_H_
#define UNIAT_MODELS_FRAME_MODEL_H_

#include <vector>

#include "models/model.h"
#include "models/scalar.h"
#include "models/rotation.h"

namespace uniat::models {

struct FrameKernel {
  static constexpr const char* kName = "frame";
  static constexpr const char* kDescription = "frame central perspective (collinearity)";
  static constexpr int kNumParams = 10;
  static constexpr bool kHasRatio = true;
  enum Param { kX0 = 0, kY0, kZ0, kQw, kQx, kQy, kQz, kC, kXpH, kYpH };
  static std::vector<ParamInfo> Params();

  // d = Rᵀ(x − X0).
  template <typename T>
  static void ImageVector(const T* p, const T* x, T* d) {
    T R[9];
    RotationFromQuaternion(p + kQw, R);
    const T dX = x[0] - p[kX0], dY = x[1] - p[kY0], dZ = x[2] - p[kZ0];
    d[0] = R[0] * dX + R[3] * dY + R[6] * dZ;
    d[1] = R[1] * dX + R[4] * dY + R[7] * dZ;
    d[2] = R[2] * dX + R[5] * dY + R[8] * dZ;
  }

  template <typename T>
  static bool Project(const T* p, const T* x, T* xp) {
    T d[3];
    ImageVector(p, x, d);
    if (d[2] == Constant<T>(0.0)) return false;
    xp[0] = p[kXpH] - p[kC] * d[0] / d[2];
    xp[1] = p[kYpH] - p[kC] * d[1] / d[2];
    return true;
  }

  template <typename T>
  static bool Denominator(const T* p, const T* x, T* xi) {
    T d[3];
    ImageVector(p, x, d);
    *xi = d[2];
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

// The frame model with analytic derivatives (the solver's hot path); tests
// compare it with GeneratedTakingModel<FrameKernel>.
class FrameModel final : public TakingModel {
 public:
  FrameModel();
  std::string name() const override { return FrameKernel::kName; }
  std::string description() const override { return FrameKernel::kDescription; }
  const std::vector<ParamInfo>& params_info() const override { return info_; }

  bool Project(const double* params, const Eigen::Vector3d& x,
               Eigen::Vector2d* xp) const override;
  // Analytic: x', F_x, F_p; with kSecond F_xx, ξ, ξ_x and R_F = 0 exactly.
  bool Evaluate(const double* params, const Eigen::Vector3d& x, Order order,
                TakingDerivatives* d) const override;
  // Generated from FrameKernel by Jets (the rigorous reference).
  bool EvaluateAutodiff(const double* params, const Eigen::Vector3d& x, Order order,
                        TakingDerivatives* d) const override;
  bool ProjectionCentre(const double* params, Eigen::Vector3d* eye,
                        ParamJacobian<3>* eye_p) const override;
  // X0 Y0 Z0 = eye.
  bool SetProjectionCentre(double* params, const Eigen::Vector3d& eye) const override;
  // ξ < 0: the camera looks along −z'.
  bool InFront(const double* params, const Eigen::Vector3d& x) const override;
  // c > 0 and a non-zero quaternion.
  bool CheckParams(const double* params, std::string* error) const override;

  // x', F_x (2×3) and F_p (2×10) in closed form, into caller storage
  // (row-major): the universal residual's parameter Jacobian.
  static bool ProjectWithJacobians(const double* params, const double* x, double* xp,
                                   double* F_x, double* F_p);

 private:
  std::vector<ParamInfo> info_;
};

}  // namespace uniat::models

#endif  // UNIAT_MODELS_FRAME_MODEL_H_
