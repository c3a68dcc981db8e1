// Rotation conventions (../shared/DESIGN.md "Rotation"):
//
//   R = R_ω · R_φ · R_κ maps image-space vectors into the object system,
//   R_ω = [1 0 0; 0 cos ω −sin ω; 0 sin ω cos ω]
//   R_φ = [cos φ 0 sin φ; 0 1 0; −sin φ 0 cos φ]
//   R_κ = [cos κ −sin κ 0; sin κ cos κ 0; 0 0 1]
//
// Inside the solver a rotation is a quaternion q = (qw, qx, qy, qz) (Ceres
// order, unit norm kept by ceres::QuaternionManifold). R(q) below divides by
// |q|², so it is a rotation for any q ≠ 0 and its derivative along q is zero,
// as the manifold expects. Matrices are row-major 3×3 arrays: R[3*i + j] = r_(i+1)(j+1).

#ifndef UNIAT_MODELS_ROTATION_H_
#define UNIAT_MODELS_ROTATION_H_

#include <cmath>

#include <Eigen/Core>

#include "models/scalar.h"

namespace uniat::models {

// R = R_ω R_φ R_κ (angles in rad). Templated for Jets.
template <typename T>
void RotationFromOmegaPhiKappa(const T& omega, const T& phi, const T& kappa, T* R) {
  using std::cos;
  using std::sin;
  const T so = sin(omega), co = cos(omega);
  const T sp = sin(phi), cp = cos(phi);
  const T sk = sin(kappa), ck = cos(kappa);
  R[0] = cp * ck;
  R[1] = -cp * sk;
  R[2] = sp;
  R[3] = co * sk + so * sp * ck;
  R[4] = co * ck - so * sp * sk;
  R[5] = -so * cp;
  R[6] = so * sk - co * sp * ck;
  R[7] = so * ck + co * sp * sk;
  R[8] = co * cp;
}

// R(q) for q = (qw, qx, qy, qz), any non-zero norm.
template <typename T>
void RotationFromQuaternion(const T* q, T* R) {
  const T w = q[0], x = q[1], y = q[2], z = q[3];
  const T n2 = w * w + x * x + y * y + z * z;
  const T s = Constant<T>(1.0) / n2;
  R[0] = s * (w * w + x * x - y * y - z * z);
  R[1] = s * Constant<T>(2.0) * (x * y - w * z);
  R[2] = s * Constant<T>(2.0) * (x * z + w * y);
  R[3] = s * Constant<T>(2.0) * (x * y + w * z);
  R[4] = s * (w * w - x * x + y * y - z * z);
  R[5] = s * Constant<T>(2.0) * (y * z - w * x);
  R[6] = s * Constant<T>(2.0) * (x * z - w * y);
  R[7] = s * Constant<T>(2.0) * (y * z + w * x);
  R[8] = s * (w * w - x * x - y * y + z * z);
}

// The unit quaternion (qw ≥ 0) of a rotation matrix (row-major), Shepperd's
// method (stable for every rotation). Templated so that its derivative can be
// generated.
template <typename T>
void QuaternionFromRotation(const T* R, T* q) {
  using std::sqrt;
  const T trace = R[0] + R[4] + R[8];
  if (trace >= R[0] && trace >= R[4] && trace >= R[8]) {
    const T t = sqrt(Constant<T>(1.0) + trace) * Constant<T>(2.0);  // 4 qw
    q[0] = Constant<T>(0.25) * t;
    q[1] = (R[7] - R[5]) / t;
    q[2] = (R[2] - R[6]) / t;
    q[3] = (R[3] - R[1]) / t;
  } else if (R[0] >= R[4] && R[0] >= R[8]) {
    const T t = sqrt(Constant<T>(1.0) + R[0] - R[4] - R[8]) * Constant<T>(2.0);  // 4 qx
    q[0] = (R[7] - R[5]) / t;
    q[1] = Constant<T>(0.25) * t;
    q[2] = (R[1] + R[3]) / t;
    q[3] = (R[2] + R[6]) / t;
  } else if (R[4] >= R[8]) {
    const T t = sqrt(Constant<T>(1.0) + R[4] - R[0] - R[8]) * Constant<T>(2.0);  // 4 qy
    q[0] = (R[2] - R[6]) / t;
    q[1] = (R[1] + R[3]) / t;
    q[2] = Constant<T>(0.25) * t;
    q[3] = (R[5] + R[7]) / t;
  } else {
    const T t = sqrt(Constant<T>(1.0) + R[8] - R[0] - R[4]) * Constant<T>(2.0);  // 4 qz
    q[0] = (R[3] - R[1]) / t;
    q[1] = (R[2] + R[6]) / t;
    q[2] = (R[5] + R[7]) / t;
    q[3] = Constant<T>(0.25) * t;
  }
  if (q[0] < Constant<T>(0.0)) {
    for (int i = 0; i < 4; ++i) q[i] = -q[i];
  }
}

template <typename T>
void QuaternionFromOmegaPhiKappa(const T& omega, const T& phi, const T& kappa, T* q) {
  T R[9];
  RotationFromOmegaPhiKappa(omega, phi, kappa, R);
  QuaternionFromRotation(R, q);
}

// ω φ κ (rad) of a rotation: φ ∈ [−π/2, π/2] (sin φ = r13), κ = atan2(−r12,
// r11), ω from the rest. At φ = ±π/2 (gimbal lock) only ω ± κ is defined;
// exactly there (cos φ < 1e-14) κ = 0 and ω carries the rotation, and the
// angles returned rebuild R to rounding everywhere.
void OmegaPhiKappaFromRotation(const double* R, double* omega, double* phi, double* kappa);
void OmegaPhiKappaFromQuaternion(const double* q, double* omega, double* phi, double* kappa);

}  // namespace uniat::models

#endif  // UNIAT_MODELS_ROTATION_H_
