// The angle conventions a project may give rotations in ("rotation" in the
// project file; docs/FORMATS.md "Rotation conventions"). Each is three
// angles (a1, a2, a3), in files in this order, and a matrix product giving
// R = R_object_from_image (x − X0 = λ·R·(x' − x'_H, y' − y'_H, −c)ᵀ), with
// the elementary rotations of rotation.h
//   R_ω(ω) = [1 0 0; 0 cos ω −sin ω; 0 sin ω cos ω]
//   R_φ(φ) = [cos φ 0 sin φ; 0 1 0; −sin φ 0 cos φ]
//   R_κ(κ) = [cos κ −sin κ 0; sin κ cos κ 0; 0 0 1]
//
//   omega-phi-kappa  (ω, φ, κ):  R = R_ω(ω)·R_φ(φ)·R_κ(κ)      (DESIGN.md; the default)
//   phi-omega-kappa  (φ, ω, κ):  R = R_φ(−φ)·R_ω(ω)·R_κ(κ)     (the y-primary system of
//                    Chinese textbooks: R_φ(−φ) = [cos φ 0 −sin φ; 0 1 0; sin φ 0 cos φ],
//                    so a3 = r13 = −sin φ cos ω, b3 = r23 = −sin ω, c3 = r33 = cos φ cos ω)
//   kappa-phi-omega  (κ, φ, ω):  R = R_κ(κ)·R_φ(φ)·R_ω(ω)      (z-primary)
//
// Angles in rad here; files give them in their angle_unit.

#ifndef UNIAT_MODELS_ROTATION_CONVENTION_H_
#define UNIAT_MODELS_ROTATION_CONVENTION_H_

#include <array>
#include <string>

namespace uniat::models {

enum class RotationConvention { kOmegaPhiKappa, kPhiOmegaKappa, kKappaPhiOmega };

// "omega-phi-kappa", "phi-omega-kappa", "kappa-phi-omega"; false otherwise.
bool ParseRotationConvention(const std::string& text, RotationConvention* convention);
std::string ToString(RotationConvention convention);
// The angles' names in the convention's order, e.g. {"kappa", "phi", "omega"}.
std::array<std::string, 3> AngleNames(RotationConvention convention);

// R (row-major 3×3) of the angles a = (a1, a2, a3) in the convention's order.
void RotationFromAngles(RotationConvention convention, const double* a, double* R);
// The angles of a rotation: the middle angle in [−π/2, π/2], the others in
// (−π, π]; they rebuild R to rounding away from the gimbal lock (middle
// angle ±π/2).
void AnglesFromRotation(RotationConvention convention, const double* R, double* a);
// The same through the unit quaternion (qw, qx, qy, qz), qw >= 0.
void QuaternionFromAngles(RotationConvention convention, const double* a, double* q);
void AnglesFromQuaternion(RotationConvention convention, const double* q, double* a);

}  // namespace uniat::models

#endif  // UNIAT_MODELS_ROTATION_CONVENTION_H_
