// Cylindrical (developed) coordinates U (../shared/DESIGN.md "Cylindrical
// (developed) coordinates"): a surface measured in its development, e.g. a
// tunnel lining, a silo, a column or a rolled-out mural.
//
//   x = C + (ρ + d)·(cos(s/ρ)·e1 + sin(s/ρ)·e2) + h·e3,   [e1 e2 e3] = E = R(Ω, Φ, Κ)
//
// In: X̄ = (s, h, d) (m): s the arc length along the circumference of radius
// ρ (measured from e1 towards e2), h the height along the axis e3, d the
// offset from the surface (outwards positive). Out: x cartesian (m).
// R(Ω, Φ, Κ) = R_ω(Ω) R_φ(Φ) R_κ(Κ) as for images (DESIGN.md "Rotation"),
// so the axis e3 = (sin Φ, −sin Ω cos Φ, cos Ω cos Φ) depends on Ω and Φ
// only, and Κ turns e1, e2 about the axis: Κ is the zero azimuth of s
// (a change of Κ is a shift of s by Κ·ρ), as a shift of C along the axis is
// one of h. Both are datum choices of the developed system: free them only
// with control points given in X̄.
//
// Parameters (this order), all fixed by default: Cx Cy Cz (m) a point on the
// axis, default 0; rho (m) the radius ρ > 0, default 1; Omega Phi Kappa
// (rad) the axis frame E, default 0 (vertical axis, s = 0 towards +x). The
// angles are singular (gimbal lock) for an axis along the object x axis
// (Φ = ±π/2): choose the object axes so that the cylinder's axis is not
// along x when its orientation is to be adjusted. (Nine entries of E would
// over-parameterise the frame by its six orthonormality conditions.)
//
// Inverse (cartesian → developed): v = Eᵀ(x − C), h = v3, ρ_p = |(v1, v2)|,
// s = ρ·atan2(v2, v1) with s in (−πρ, πρ], d = ρ_p − ρ. Undefined on the
// axis (ρ_p = 0), where Inverse returns false (see CylinderInverse for the
// message).

#ifndef UNIAT_MODELS_CYLINDER_TRANSFORM_H_
#define UNIAT_MODELS_CYLINDER_TRANSFORM_H_

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "models/model.h"
#include "models/rotation.h"
#include "models/scalar.h"

namespace uniat::models {

struct CylinderKernel {
  static constexpr const char* kName = "cylinder";
  static constexpr const char* kDescription =
      "cylindrical (developed) coordinates (s, h, d) on a cylinder of radius rho";
  static constexpr int kNumParams = 7;
  static constexpr bool kUsesEye = false;
  static constexpr bool kIsAffine = false;
  enum Param { kCx = 0, kCy, kCz, kRho, kOmega, kPhi, kKappa };
  static std::vector<ParamInfo> Params();

  template <typename T>
  static bool Apply(const T* p, const T* /*eye*/, const T* Xbar, T* x) {
    using std::cos;
    using std::sin;
    if (!(p[kRho] > Constant<T>(0.0))) return false;
    T E[9];  // row-major: E[3*i + k] = component i of e_(k+1)
    RotationFromOmegaPhiKappa(p[kOmega], p[kPhi], p[kKappa], E);
    // s·(1/ρ): a Jet divides so, and Apply (double) must round alike.
    const T angle = Xbar[0] * (Constant<T>(1.0) / p[kRho]);
    const T radius = p[kRho] + Xbar[2];
    const T u1 = radius * cos(angle), u2 = radius * sin(angle);
    for (int i = 0; i < 3; ++i) {
      x[i] = p[kCx + i] + u1 * E[3 * i] + u2 * E[3 * i + 1] + Xbar[1] * E[3 * i + 2];
    }
    return true;
  }
};

// The message for a point on the axis, whose developed coordinates are undefined.
inline constexpr const char* kCylinderOnAxisError =
    "cylinder: point is on the axis; its developed coordinates are undefined";

// X̄ = (s, h, d) of a cartesian point x (m) for cylinder parameters `params`
// (CylinderKernel order); s in (−πρ, πρ]. False with *error (if not null)
// set to kCylinderOnAxisError for a point on the axis (its distance from the
// axis below 1e-12 of its distance from C, where the azimuth is lost in
// rounding), or a message for ρ <= 0.
bool CylinderInverse(const double* params, const Eigen::Vector3d& x, Eigen::Vector3d* Xbar,
                     std::string* error);

std::unique_ptr<ObjectTransform> MakeCylinderTransform();

}  // namespace uniat::models

#endif  // UNIAT_MODELS_CYLINDER_TRANSFORM_H_
