// Pushbroom (linear-array) taking model F with time-dependent orientation
// (../shared/DESIGN.md "Pushbroom"; Mark & Bauer's scanner case, eqs. 12, 15).
//
// Image: (line ℓ, sample s) in px. Scan time of line ℓ (s):
//
//   t = (ℓ − ℓ_c)·Δt
//   C(t) = C0 + C1·t + C2·t² + C3·t³                      projection centre (m)
//   ω(t) = ω0 + ω1·t + ω2·t²,  φ(t), κ(t) likewise        attitude (rad)
//   R(t) = R_ω R_φ R_κ (models/rotation.h)                 R_object_from_image
//
// The detector line lies along y' at x' = 0: detector s sees the direction
// R(t)·(0, (s − s_c)·p, −c). With d(t) = R(t)ᵀ(x − C(t)) (image-space vector
// of the point at time t; frame collinearity x' = −c·d1/d3, y' = −c·d2/d3):
//
//   ground → image: t* solves x'(x; C(t), R(t)) = 0, i.e. d1(t*) = 0,
//                   ℓ = ℓ_c + t*/Δt,   s = s_c + y'(t*)/p = s_c − (c/p)·d2/d3.
//
// t* is found by Newton on t from t = 0 (whose first step is the linear
// prediction), converged to rounding; where Newton fails or leaves the time
// range |t| <= kMaxLinesFromCentre·|Δt| a bracketing search with safeguarded
// Newton/bisection takes over. A point the line never sees (no root in that
// range) or sees from behind (d3 >= 0 at t*: the sensor looks along −z')
// does not project: the model returns false and ScanTimeMessage says why.
//
// Derivatives (Evaluate): analytic first derivatives w.r.t. the point and all
// parameters, including the implicit time term (dt*/dz = −(∂d1/∂z)/(∂d1/∂t)
// at t*, the same as −(∂x'/∂z)/(∂x'/∂t) there) and analytic second
// derivatives w.r.t. the point (with t*'s second derivative). EvaluateAutodiff
// is the Jet version of everything (the rigorous reference): Jets take one
// Newton step (nested Jets two) from the converged double t*, which carries
// t*'s first (and second) derivatives exactly. By default no denominator:
// has_ratio is false and R_F = F_xx (a ratio form is an option, see the
// constructor). Doubles take sin, cos of ω0 φ0 κ0 once per point and those
// of ω(t) etc. by the addition theorem (no trigonometric call inside the
// iteration); Jets call sin, cos directly: the two agree to ~2e-11 px.
//
// In: x, cartesian object point (m). Out: (ℓ, s) (px). c and p are in
// metres (x', y' in m inside), so only c/p (px per unit tan) enters s.
//
// Parameters (this order, 26; the order of ../shared/vectors/pushbroom.json):
//   C0x C0y C0z (m), C1x C1y C1z (m/s), C2x C2y C2z (m/s²), C3x C3y C3z (m/s³),
//   omega0 omega1 omega2 (rad, rad/s, rad/s²), phi0 phi1 phi2, kappa0 kappa1
//   kappa2 (likewise), c (m, focal length), p (m, detector pitch), dt (s,
//   line period), l_c (px, centre line), s_c (px, centre sample).
// Orbit and attitude coefficients are one per image (kImage); C0, C1 and the
// angles' offsets and rates are adjustable by default, the quadratic and
// cubic terms fixed (over a scene of seconds they are determined by the
// ephemeris far better than by image points, and freed they are nearly
// collinear with the lower terms). c p dt l_c s_c are the camera's (kCamera),
// fixed by default; c (or s_c) may be freed, never c together with p (only
// c/p enters).

#ifndef UNIAT_MODELS_PUSHBROOM_MODEL_H_
#define UNIAT_MODELS_PUSHBROOM_MODEL_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "models/model.h"

namespace uniat::models {

struct PushbroomKernel {
  static constexpr const char* kName = "pushbroom";
  static constexpr const char* kDescription =
      "pushbroom linear array, polynomial orbit and attitude in time";
  static constexpr int kNumParams = 26;
  static constexpr bool kHasRatio = false;
  enum Param {
    kC0x = 0, kC0y, kC0z, kC1x, kC1y, kC1z, kC2x, kC2y, kC2z, kC3x, kC3y, kC3z,
    kOmega0, kOmega1, kOmega2, kPhi0, kPhi1, kPhi2, kKappa0, kKappa1, kKappa2,
    kC, kP, kDt, kLineC, kSampleC
  };
  // Points further than this many lines from ℓ_c are not searched for.
  static constexpr double kMaxLinesFromCentre = 1.0e6;
  static std::vector<ParamInfo> Params();

  // (ℓ, s) of x, t* solved in double and refined by Newton steps in T's
  // arithmetic (T = double: none; ceres::Jet: one; nested Jet: two, for
  // second derivatives). Instantiated in the .cc for double,
  // Jet<double, 29>, Jet<double, 3> and Jet<Jet<double, 3>, 3>.
  template <typename T>
  static bool Project(const T* p, const T* x, T* line_sample);
  // (ℓ, s) at a given scan time t (s), no iteration: ℓ = ℓ_c + t/Δt and
  // s = s_c + y'(t)/p (x' need not vanish there). Same instantiations.
  template <typename T>
  static bool ProjectAtTime(const T* p, const T* x, const T& t, T* line_sample);
  // C(0) = C0.
  template <typename T>
  static bool ProjectionCentre(const T* p, T* eye) {
    eye[0] = p[kC0x];
    eye[1] = p[kC0y];
    eye[2] = p[kC0z];
    return true;
  }
};

// Why a point does or does not project.
enum class ScanTimeStatus {
  kOk = 0,
  kBadParams,  // c <= 0, p <= 0, Δt = 0 or a non-finite value
  kNoRoot,     // no line within kMaxLinesFromCentre sees the point
  kBehind,     // the line that contains it sees it from behind (d3 >= 0)
};
// One line for people, e.g. "no image line within 1e+06 lines of l_c sees the point".
std::string ScanTimeMessage(ScanTimeStatus status);

// The checks every linear-array model's parameters share: all `info.size()`
// values finite ("<model> parameter <name> is not finite"), the focal
// length p[c] > 0, the detector pitch p[pitch] > 0 and the line period
// p[dt] ≠ 0; says which fails in *error.
bool CheckLineSensorParams(const std::string& model, const std::vector<ParamInfo>& info,
                           const double* p, int c, int pitch, int dt, std::string* error);

// The scan time t* and its derivatives (the implicit-time terms).
struct ScanTimeDerivatives {
  double t_star = 0.0;                                           // s
  Eigen::RowVector3d t_x = Eigen::RowVector3d::Zero();           // ∂t*/∂x (s/m)
  Eigen::Matrix<double, 1, PushbroomKernel::kNumParams> t_p =    // ∂t*/∂p
      Eigen::Matrix<double, 1, PushbroomKernel::kNumParams>::Zero();
  Eigen::Matrix3d t_xx = Eigen::Matrix3d::Zero();                // ∂²t*/∂x² (kSecond only)
};

class PushbroomModel final : public TakingModel {
 public:
  using Kernel = PushbroomKernel;
  static constexpr int kNumParams = Kernel::kNumParams;

  // ratio_form: report the sample's denominator ξ = d3(t*(x), x) (m, < 0 in
  // front; total derivatives through t*) with has_ratio = true and
  // R_F = F_xx + (F_xᵀξ_x + ξ_xᵀF_x)/ξ, so that the universal form carries
  // the sample's perspective ratio (paper eq. 15) and R_F only the rest.
  // Registered "pushbroom" is the plain form (has_ratio = false, R_F = F_xx).
  explicit PushbroomModel(bool ratio_form = false);
  std::string name() const override { return Kernel::kName; }
  std::string description() const override { return Kernel::kDescription; }
  const std::vector<ParamInfo>& params_info() const override { return info_; }

  // (ℓ, s) by Newton on t (value only).
  bool Project(const double* params, const Eigen::Vector3d& x,
               Eigen::Vector2d* line_sample) const override;
  // Analytic value, first derivatives and (kSecond) the Hessian w.r.t. x;
  // has_ratio = false and R_F = F_xx unless constructed with ratio_form.
  bool Evaluate(const double* params, const Eigen::Vector3d& x, Order order,
                TakingDerivatives* d) const override;
  // Everything by Jets through PushbroomKernel::Project (the reference).
  bool EvaluateAutodiff(const double* params, const Eigen::Vector3d& x, Order order,
                        TakingDerivatives* d) const override;
  // The implicit variable τ is the scan time t (s): (ℓ, s) and the first
  // derivatives at a given t, no iteration (EvaluateAtScanTime); kSecond is
  // refused (the Hessian is only defined at the root).
  bool EvaluateAtTau(const double* params, const Eigen::Vector3d& x, double tau, Order order,
                     TakingDerivatives* d) const override;
  // C(0) = C0, ∂/∂C0 = I.
  bool ProjectionCentre(const double* params, Eigen::Vector3d* eye,
                        ParamJacobian<3>* eye_p) const override;
  // Moves C0 only (C1.. and the attitude unchanged).
  bool SetProjectionCentre(double* params, const Eigen::Vector3d& eye) const override;
  // The line that contains x sees it in front (d3 < 0 at t*).
  bool InFront(const double* params, const Eigen::Vector3d& x) const override;
  // c > 0, p > 0, Δt ≠ 0 (all finite).
  bool CheckParams(const double* params, std::string* error) const override;

  // The scan time t* (s) at which the detector line sees x (x'(t*) = 0):
  // kOk, or why not (t* is then unset, except with kBehind).
  static ScanTimeStatus SolveScanTime(const double* params, const Eigen::Vector3d& x,
                                      double* t_star);
  // The same restricted to a bracket [t_lo, t_hi] (s) over which d1(t) must
  // change sign: safeguarded Newton/bisection (the fallback of SolveScanTime).
  static ScanTimeStatus SolveScanTimeInBracket(const double* params, const Eigen::Vector3d& x,
                                               double t_lo, double t_hi, double* t_star);
  // Empty if x projects, else why not (for messages to users).
  static std::string WhyNotProjected(const double* params, const Eigen::Vector3d& x);

  // Value and analytic derivatives at a GIVEN scan time t (s), without
  // iterating: the derivatives carry the implicit-time term as if t were
  // the root (∂t/∂z = −(∂d1/∂z)/(∂d1/∂t) at t). At t = t* this is Evaluate;
  // a segment table that predicts t gets the universal residual's
  // parameter Jacobian from it. `t_d` (optional) receives t and its
  // derivatives (t_xx with kSecond).
  static bool EvaluateAtScanTime(const double* params, const Eigen::Vector3d& x, double t,
                                 Order order, TakingDerivatives* d, ScanTimeDerivatives* t_d,
                                 bool ratio_form = false);
  // Evaluate plus the scan time and its derivatives.
  static bool EvaluateWithScanTime(const double* params, const Eigen::Vector3d& x, Order order,
                                   TakingDerivatives* d, ScanTimeDerivatives* t_d,
                                   bool ratio_form = false);

  // Image → ground at the height Z (m) of the cartesian system: the ray of
  // detector s at the scan time of line ℓ (t = (ℓ − ℓ_c)·Δt, known: no
  // iteration) meets the plane z = Z. False if the ray is parallel to the
  // plane or meets it behind the sensor.
  static bool ImageToGround(const double* params, double line, double sample, double Z,
                            Eigen::Vector3d* x);

 private:
  std::vector<ParamInfo> info_;
  bool ratio_form_ = false;
};

}  // namespace uniat::models

#endif  // UNIAT_MODELS_PUSHBROOM_MODEL_H_
