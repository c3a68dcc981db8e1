// Circular-orbit pushbroom taking model F: the paper's SPOT model (Mark &
// Bauer; ../shared/DESIGN.md "Pushbroom": "constant speed on the osculating
// circle, linear attitude, earth rotation"). The detector geometry and the
// image coordinates are those of the polynomial pushbroom
// (pushbroom_model.h); only C(t) and R(t) differ.
//
// Object system: earth-fixed geocentric cartesian (m), z the earth's axis.
// The inertial frame of the orbit coincides with it at t = 0 and the earth
// turns by θ(t) = ω_E·t about z relative to it (ω_E = 7.2921150e-5 rad/s,
// eastward), so inertial vectors reach the earth-fixed system by
// Rz(−θ) = [cos θ  sin θ  0; −sin θ  cos θ  0; 0 0 1].
//
// Scan time of line ℓ (s): t = (ℓ − ℓ_c)·Δt.
// Orbit (inertial), node longitude Ω, inclination i, argument of latitude u:
//   n̂ = (cos Ω, sin Ω, 0)                    ascending node direction
//   m̂ = (−sin Ω cos i, cos Ω cos i, sin i)   in-plane, 90° ahead of the node
//   ĥ = n̂ × m̂ = (sin Ω sin i, −cos Ω sin i, cos i)   orbit normal
//   u(t) = u0 + u̇·t,  r̂(t) = cos u·n̂ + sin u·m̂,  t̂(t) = −sin u·n̂ + cos u·m̂
// Projection centre (earth-fixed):  C(t) = r·Rz(−θ(t))·r̂(t)
// Attitude: the orbital (local-vertical) frame O(t) = Rz(−θ)·[t̂ ĥ r̂]
// (image x' along track, y' along the orbit normal, z' up: the sensor looks
// along −z' at the nadir), turned by roll ω, pitch φ, yaw κ linear in time:
//   R(t) = O(t) · R_ω R_φ R_κ (ω0 + ω1·t, φ0 + φ1·t, κ0 + κ1·t)   (rotation.h)
// R maps image vectors into the earth-fixed system, as everywhere.
//
// Detector along y' at x' = 0 (as the pushbroom): with d(t) = R(t)ᵀ(x − C(t)),
//   ground → image: t* solves d1(t*) = 0 (Newton on t from t = 0, then a
//   bracketing search within |t| <= MaxScanTime: min(1e6 lines, a quarter
//   revolution π/(2|u̇|), beyond which the orbit would see the point again
//   from the other side of the earth)), ℓ = ℓ_c + t*/Δt,
//   s = s_c − (c/p)·d2(t*)/d3(t*).
// A point no line sees in that range, sees from behind (d3 >= 0), or that
// the earth hides (the sight line from C(t*) passes within
// kOcclusionRadius = 6 350 000 m of the centre, inside the WGS84 ellipsoid:
// the other, far-side root of d1 that every point has within half a
// revolution) does not project (false; WhyNotProjected says why; the
// status is kBehind for both of the last two).
//
// Derivatives (Evaluate): analytic first derivatives w.r.t. the point and
// all 17 parameters including the implicit-time term t_z = −(∂d1/∂z)/(∂d1/∂t)
// at t*, and analytic second derivatives w.r.t. the point (with t*'s second
// derivative): every parameter moves R(t) by an infinitesimal rotation and
// C(t) by a displacement, and the pushbroom's formulas apply
// (circular_orbit_pushbroom_model.cc). EvaluateAutodiff is the reference,
// generated (generated_model.h) from one templated kernel: t* solved in
// double and one Newton step in Jet arithmetic (two in nested Jets) from the
// root carry its first (second) derivatives exactly. No denominator:
// has_ratio = false and R_F = F_xx.
//
// In: x, earth-fixed geocentric point (m). Out: (ℓ, s) (px). c and p in m.
//
// Parameters (this order, 17):
//   r (m) orbit radius; incl (rad) inclination; lon_node (rad) earth-fixed
//   longitude of the ascending node at t = 0; u0 (rad) argument of latitude
//   at t = 0; u_rate (rad/s) du/dt (2π/period; negative flies backwards);
//   omega_e (rad/s) earth rotation rate, fixed (set 0 for an inertial
//   object system);
//   omega0 omega1 phi0 phi1 kappa0 kappa1 (rad, rad/s): roll, pitch, yaw
//   relative to the orbital frame at t = 0 and their rates;
//   c (m) focal length, p (m) detector pitch, dt (s) line period,
//   l_c (px) centre line (t = 0), s_c (px) centre sample.
// Orbit and attitude one per image (kImage), adjustable (omega_e fixed);
// c p dt l_c s_c the camera's (kCamera), fixed. Defaults: a SPOT-like
// sun-synchronous orbit (r = 7 208 137 m, incl = 98.7°, u_rate from Kepler,
// 1.03165e-3 rad/s: a 101.5 min period), nadir looking, c = 1.082 m,
// p = 13 µm, dt = 1.5 ms, l_c = s_c = 2999.5 px (6000 × 6000 px).
//
// The attitude is relative to the local orbital frame of the inertial
// orbit, as a satellite's attitude control holds it; in the earth-fixed
// system that frame (and the sensor) turns by Rz(−ω_E t) like everything
// inertial. A yaw steering that compensates the earth's rotation under the
// line is a kappa0/kappa1 of the user's choice. Doubles take the
// sines and cosines at t by the addition theorem from those at t = 0 (no
// trigonometric call inside the Newton iteration over a scene); Jets call
// sin and cos: the two agree to ~1e-11 px.

#ifndef UNIAT_MODELS_CIRCULAR_ORBIT_PUSHBROOM_MODEL_H_
#define UNIAT_MODELS_CIRCULAR_ORBIT_PUSHBROOM_MODEL_H_

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "models/model.h"
#include "models/taking/line_scanner/pushbroom_model.h"  // ScanTimeStatus

namespace uniat::models {

inline constexpr double kEarthRotationRate = 7.2921150e-5;  // ω_E (rad/s), IERS

struct CircularOrbitPushbroomKernel {
  static constexpr const char* kName = "circular-orbit-pushbroom";
  static constexpr const char* kDescription =
      "pushbroom on a circular orbit, linear attitude, earth rotation (SPOT)";
  static constexpr int kNumParams = 17;
  static constexpr bool kHasRatio = false;
  enum Param {
    kRadius = 0, kIncl, kLonNode, kU0, kURate, kOmegaE,
    kOmega0, kOmega1, kPhi0, kPhi1, kKappa0, kKappa1,
    kC, kP, kDt, kLineC, kSampleC
  };
  static constexpr double kMaxLinesFromCentre = 1.0e6;
  static std::vector<ParamInfo> Params();

  // (ℓ, s) of x: t* in double, then Newton steps in T's arithmetic.
  // Instantiated in the .cc for double, Jet<double, 20>, Jet<double, 3> and
  // Jet<Jet<double, 3>, 3>.
  template <typename T>
  static bool Project(const T* p, const T* x, T* line_sample);
  // (ℓ, s) at a given scan time t (s), no iteration (x' need not vanish).
  template <typename T>
  static bool ProjectAtTime(const T* p, const T* x, const T& t, T* line_sample);
  // C(0).
  template <typename T>
  static bool ProjectionCentre(const T* p, T* eye);
};

class CircularOrbitPushbroomModel final : public TakingModel {
 public:
  using Kernel = CircularOrbitPushbroomKernel;
  static constexpr int kNumParams = Kernel::kNumParams;

  // Radius (m) of the sphere about the earth's centre that hides points
  // behind it: below the WGS84 polar radius 6 356 752 m, so no sight line to
  // a point on or above the ellipsoid that the earth does not hide enters it.
  static constexpr double kOcclusionRadius = 6.35e6;

  CircularOrbitPushbroomModel();
  std::string name() const override { return Kernel::kName; }
  std::string description() const override { return Kernel::kDescription; }
  const std::vector<ParamInfo>& params_info() const override { return info_; }

  bool Project(const double* params, const Eigen::Vector3d& x,
               Eigen::Vector2d* line_sample) const override;
  // Analytic: value, F_x, F_p (implicit time included), F_xx.
  bool Evaluate(const double* params, const Eigen::Vector3d& x, Order order,
                TakingDerivatives* d) const override;
  // Everything by Jets through the kernel (the reference).
  bool EvaluateAutodiff(const double* params, const Eigen::Vector3d& x, Order order,
                        TakingDerivatives* d) const override;
  // C(0) and its Jacobian (columns r, incl, lon_node, u0).
  // τ is the scan time t (s): EvaluateAtScanTime (kValue, kFirst only).
  bool EvaluateAtTau(const double* params, const Eigen::Vector3d& x, double tau, Order order,
                     TakingDerivatives* d) const override;
  bool ProjectionCentre(const double* params, Eigen::Vector3d* eye,
                        ParamJacobian<3>* eye_p) const override;
  // r = |eye|; lon_node and u0 put C(0) on eye with incl kept and the
  // direction of flight (cos u0's sign: ascending or descending) kept where
  // possible. False if |eye_z|/|eye| > sin(incl) (the orbit never gets there).
  bool SetProjectionCentre(double* params, const Eigen::Vector3d& eye) const override;
  // The line that contains x sees it in front (d3 < 0 at t*).
  bool InFront(const double* params, const Eigen::Vector3d& x) const override;
  // All finite, r > 0, c > 0, p > 0, dt ≠ 0.
  bool CheckParams(const double* params, std::string* error) const override;

  // The largest |t| searched (s): min(1e6·|dt|, π/(2|u_rate|)).
  static double MaxScanTime(const double* params);
  // C(t) (m) and R(t) (image → earth-fixed) at scan time t (s).
  static bool OrientationAt(const double* params, double t, Eigen::Vector3d* C,
                            Eigen::Matrix3d* R);
  // t* with x'(t*) = 0, or why not.
  static ScanTimeStatus SolveScanTime(const double* params, const Eigen::Vector3d& x,
                                      double* t_star);
  // Value and analytic derivatives at a GIVEN scan time t (s), without
  // iterating, the implicit-time terms taken as if t were the root (as
  // PushbroomModel::EvaluateAtScanTime): at t = t* this is Evaluate; a
  // segment table that predicts t gets the parameter Jacobian from it.
  static bool EvaluateAtScanTime(const double* params, const Eigen::Vector3d& x, double t,
                                 Order order, TakingDerivatives* d);
  // Empty if x projects, else why not (for messages to users).
  static std::string WhyNotProjected(const double* params, const Eigen::Vector3d& x);
  // Image → ground on the sphere |x| = radius (m) about the earth's centre:
  // the ray of detector `sample` at the scan time of `line`, its first
  // intersection in front of the sensor. False if the ray misses it.
  static bool ImageToGround(const double* params, double line, double sample, double radius,
                            Eigen::Vector3d* x);

 private:
  std::vector<ParamInfo> info_;
};

std::unique_ptr<TakingModel> MakeCircularOrbitPushbroomModel();

}  // namespace uniat::models

#endif  // UNIAT_MODELS_CIRCULAR_ORBIT_PUSHBROOM_MODEL_H_
