// Two-media refraction U after Höhle (../shared/DESIGN.md "Two-media"; Mark &
// Bauer's two-media example): a horizontal interface (water surface) z = z_w,
// the camera above it in a medium of refractive index n_a ("n_α"), the object
// point below it in n_b ("n_β"), N = n_b/n_a. The viewpoint `eye` is the
// image's projection centre (X0, Y0, Z0), so this U is one per image; its
// dependence on the centre is U_eye.
//
// With h = Z0 − z_w (> 0, camera height above the interface), d = z_w − Z
// (> 0, depth of the point), (dx, dy) = (X − X0, Y − Y0) and F = |(dx, dy)|
// (the point's horizontal distance from the camera's nadir), the ray from the
// camera meets the interface at the horizontal distance r from the nadir that
// solves Snell's law n_a sin θ_a = n_b sin θ_b:
//
//   F − r·(1 + d/(h·N·K)) = 0,   K = sqrt(1 + (N² − 1)/N² · r²/h²).
//
// It is solved for q = r/F (regular at the nadir F = 0, where q = 1/(1 + c)):
//
//   g(q) = q·(1 + c/K) − 1 = 0,  c = d/(h·N),  K = sqrt(1 + a·F²·q²),
//   a = (N² − 1)/(N²·h²),        g'(q) = 1 + c/K³ > 0 (a unique root in (0, 1]),
//
// by safeguarded Newton to rounding error in double; Jets then take two
// Newton steps from the converged q in their own arithmetic, which carry the
// first and second derivatives of the implicit solution exactly (value
// unchanged: the Jet value is the double one bit for bit). Only F² enters,
// so the nadir F = 0 is regular, derivatives included.
//
// Three registered variants of the same kernel (all: In X̄ = (X, Y, Z) the
// true point, cartesian, m; Out x cartesian, m):
//
//   "two-media"            the virtual point on the straight continuation of
//                          the air ray, below the true point:
//                            x = (X, Y, z_w − d/(N·K)).
//                          Same image coordinates through a central
//                          perspective at `eye` as the refraction point, and
//                          smoother (DESIGN.md: ~3.6× fewer table segments).
//                          The default.
//   "two-media-interface"  the paper's refraction point P_G on the interface:
//                            x = (X0 + q·dx, Y0 + q·dy, z_w),  q = r/F.
//   "two-media-one-step"   P_G as above with the paper's one-step formula
//                          (eq. 17) instead of the rigorous r: f(r) at the
//                          paraxial r0 = F/(1 + c) to second order,
//                            r = r0 − f/f' − f''·f²/(2 f'³),
//                            f = c·r0·(1 − 1/K0), f' = −1 − c/K0³,
//                            f'' = 3·c·a·r0/K0⁵,  K0 = sqrt(1 + a·r0²).
//                          Closed form; its error grows with the incidence
//                          angle and the depth (up to 1e-7 m in the
//                          reference vectors: 87 m above, 18 m deep, 29°).
//
// Points at or above the interface (d <= 0) pass unchanged, x = X̄: U is
// continuous at z = z_w but has a kink there (the derivatives jump), so no
// table segment may straddle it (KinkPlane reports Z = z_w; segment tables
// split there). Undefined (false) if the camera is at or
// below the interface (h <= 0; see CheckEye) or an index is not positive.
//
// Inverse (given the same eye): the identity at and above the interface;
// below it, for "two-media" only, the true point under a virtual one at
// apparent depth e = z_w − z: r = F·h/(h + e), Z = z_w − e·N·K(r). The
// interface variants map a whole underwater ray to one P_G: no inverse there.
//
// Parameters (this order): z_w (m) the interface height, default 0, fixed by
// default; n_a (1) the camera's medium, default 1.0, fixed; n_b (1) the
// point's medium, default 1.34 (water), fixed.

#ifndef UNIAT_MODELS_TWO_MEDIA_TRANSFORM_H_
#define UNIAT_MODELS_TWO_MEDIA_TRANSFORM_H_

#include <cmath>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <ceres/jet.h>

#include "models/model.h"
#include "models/scalar.h"

namespace uniat::models {

enum class TwoMediaOutput {
  kVirtualPoint,    // "two-media"
  kInterfacePoint,  // "two-media-interface"
  kOneStep,         // "two-media-one-step"
};

namespace two_media_detail {

// The double value inside a double or (nested) Jet.
inline double ScalarPart(double v) { return v; }
template <typename U, int N>
double ScalarPart(const ceres::Jet<U, N>& j) {
  return ScalarPart(j.a);
}

// 1/y. Kernels write x/y as x·(1/y): a Jet divides so (ceres::Jet
// operator/), and the double path must round alike for Evaluate and Apply
// to agree bit for bit.
template <typename T>
T Recip(const T& y) {
  return Constant<T>(1.0) / y;
}

}  // namespace two_media_detail

// q = r/F solving g(q) = q·(1 + c/K) − 1 = 0, K = sqrt(1 + a·F2·q²), to
// rounding error (safeguarded Newton), for c >= 0, F2 = F² >= 0 and any a
// (a < 0 when N < 1). False if it does not converge (not seen; a guard).
bool SolveTwoMediaRatio(double c, double a, double F2, double* q);

template <TwoMediaOutput kOutput>
struct TwoMediaKernel {
  static constexpr const char* kName = kOutput == TwoMediaOutput::kVirtualPoint ? "two-media"
                                       : kOutput == TwoMediaOutput::kInterfacePoint
                                           ? "two-media-interface"
                                           : "two-media-one-step";
  static constexpr const char* kDescription =
      kOutput == TwoMediaOutput::kVirtualPoint
          ? "two-media refraction (Hoehle), virtual point on the air ray below the point"
      : kOutput == TwoMediaOutput::kInterfacePoint
          ? "two-media refraction (Hoehle), refraction point on the interface"
          : "two-media refraction (Hoehle), paper's one-step formula (eq. 17), interface point";
  static constexpr int kNumParams = 3;
  static constexpr bool kUsesEye = true;
  static constexpr bool kIsAffine = false;
  enum Param { kZw = 0, kNa, kNb };
  static std::vector<ParamInfo> Params();

  // q = r/F for the point, with derivatives in T. c, a, F2 as above.
  template <typename T>
  static bool Ratio(const T& c, const T& a, const T& F2, T* q) {
    using std::sqrt;
    const T one = Constant<T>(1.0);
    if constexpr (kOutput == TwoMediaOutput::kOneStep) {
      // The paper's one-step formula, written in q = r/F (everything in F²).
      const T q0 = two_media_detail::Recip(one + c);
      const T aR2 = a * F2 * q0 * q0;  // a·r0²
      const T K0 = sqrt(one + aR2);
      const T K0_3 = K0 * K0 * K0;
      // f/F = c·q0·(1 − 1/K0), with 1 − 1/K0 = a·r0²/(K0·(K0 + 1)) (no cancellation).
      const T f = c * q0 * aR2 * two_media_detail::Recip(K0 * (K0 + one));
      const T fp = -one - c * two_media_detail::Recip(K0_3);
      // f''·f²/(2 f'³)/F = 3·c·a·q0·F²·(f/F)²/(2·K0⁵·f'³).
      const T K0_5 = K0_3 * K0 * K0;
      const T second = Constant<T>(1.5) * c * a * F2 * q0 * f * f *
                       two_media_detail::Recip(K0_5 * fp * fp * fp);
      *q = q0 - f * two_media_detail::Recip(fp) - second;
      return true;
    } else {
      double q_value;
      if (!SolveTwoMediaRatio(two_media_detail::ScalarPart(c), two_media_detail::ScalarPart(a),
                              two_media_detail::ScalarPart(F2), &q_value)) {
        return false;
      }
      *q = Constant<T>(q_value);
      if constexpr (!std::is_same_v<T, double>) {
        // Newton steps in T from the converged root: the first gives the
        // implicit function's first derivatives, the second its second. The
        // step's own value (rounding) is dropped so that the value stays the
        // double one exactly.
        for (int step = 0; step < 2; ++step) {
          const T K = sqrt(one + a * F2 * *q * *q);
          const T g = *q * (one + c / K) - one;
          const T delta = -g / (one + c / (K * K * K));
          *q = *q + (delta - Constant<T>(two_media_detail::ScalarPart(delta)));
        }
      }
      return true;
    }
  }

  template <typename T>
  static bool Apply(const T* p, const T* eye, const T* Xbar, T* x) {
    using std::sqrt;
    const T zero = Constant<T>(0.0), one = Constant<T>(1.0);
    const T h = eye[2] - p[kZw];
    if (!(h > zero) || !(p[kNa] > zero) || !(p[kNb] > zero)) return false;
    const T d = p[kZw] - Xbar[2];
    if (!(d > zero)) {  // at or above the interface: unchanged
      for (int i = 0; i < 3; ++i) x[i] = Xbar[i];
      return true;
    }
    const T N = p[kNb] * two_media_detail::Recip(p[kNa]);
    const T dx = Xbar[0] - eye[0], dy = Xbar[1] - eye[1];
    const T F2 = dx * dx + dy * dy;
    const T c = d * two_media_detail::Recip(h * N);
    const T a = (N * N - one) * two_media_detail::Recip(N * N * h * h);
    T q;
    if (!Ratio(c, a, F2, &q)) return false;
    if constexpr (kOutput == TwoMediaOutput::kVirtualPoint) {
      const T K = sqrt(one + a * F2 * q * q);
      x[0] = Xbar[0];
      x[1] = Xbar[1];
      x[2] = p[kZw] - d * two_media_detail::Recip(N * K);
    } else {
      x[0] = eye[0] + q * dx;
      x[1] = eye[1] + q * dy;
      x[2] = p[kZw];
    }
    return true;
  }
};

// The horizontal distance r (m) from the camera's nadir to the refraction
// point, rigorous (Snell to rounding error), for parameters z_w n_a n_b, the
// camera `eye` and an underwater point X̄. False if the point is not below
// the interface or the camera not above it.
bool TwoMediaRefractionRadius(const double* params, const Eigen::Vector3d& eye,
                              const Eigen::Vector3d& Xbar, double* r);

// The three variants; each checks n_a, n_b > 0 (CheckParams) and a camera
// above the interface (CheckEye).
std::unique_ptr<ObjectTransform> MakeTwoMediaTransform();           // "two-media"
std::unique_ptr<ObjectTransform> MakeTwoMediaInterfaceTransform();  // "two-media-interface"
std::unique_ptr<ObjectTransform> MakeTwoMediaOneStepTransform();    // "two-media-one-step"

}  // namespace uniat::models

#endif  // UNIAT_MODELS_TWO_MEDIA_TRANSFORM_H_
