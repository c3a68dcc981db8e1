#include "models/taking/line_scanner/pushbroom_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Geometry>
#include <ceres/jet.h>

#include "models/generated_model.h"
#include "models/rotation.h"
#include "models/scalar.h"
#include "models/taking/line_scanner/scan_time_search.h"

namespace uniat::models {
namespace {

using K = PushbroomKernel;

inline double ScalarPart(double v) { return v; }
template <typename U, int N>
double ScalarPart(const ceres::Jet<U, N>& j) {
  return ScalarPart(j.a);
}

// The derivative order a scalar type carries: double 0, Jet 1, Jet of Jets 2.
template <typename T>
struct DerivativeOrder {
  static constexpr int kValue = 0;
};
template <typename U, int N>
struct DerivativeOrder<ceres::Jet<U, N>> {
  static constexpr int kValue = 1 + DerivativeOrder<U>::kValue;
};

// The line's geometry at scan time t (0-based indices: d[0] = d1 of the
// header). Columns of R: a = R e1, b = R e2, n = R e3; the angular velocity
// w (object frame, rad/s) gives dR/dt = [w]× R, built from
// ∂R/∂ω = [e1]× R, ∂R/∂φ = [u_φ]× R with u_φ = R_ω e2 = (0, cos ω, sin ω),
// ∂R/∂κ = [n]× R.
template <typename T>
struct LineState {
  T t2, t3;
  T C[3], C_t[3];  // C(t) (m), dC/dt (m/s)
  T R[9];          // R(t), row-major
  T u_phi[3];      // rotation axis of φ (object frame)
  T angle_t[3];    // dω/dt, dφ/dt, dκ/dt (rad/s)
  T w[3];          // angular velocity (rad/s)
  T Delta[3];      // x − C(t)
  T d[3];          // R(t)ᵀ (x − C(t))
  T m0[3];         // a × Delta
  T d0_t;          // ∂d[0]/∂t at fixed x and parameters
};

// Everything but the trigonometry, from sin and cos of ω(t), φ(t), κ(t).
template <typename T>
void FillLineState(const T* p, const T* x, const T& t, const T& so, const T& co, const T& sp,
                   const T& cp, const T& sk, const T& ck, LineState<T>* s) {
  s->t2 = t * t;
  s->t3 = s->t2 * t;
  const T two = Constant<T>(2.0), three = Constant<T>(3.0);
  for (int m = 0; m < 3; ++m) {
    s->C[m] = p[K::kC0x + m] + p[K::kC1x + m] * t + p[K::kC2x + m] * s->t2 +
              p[K::kC3x + m] * s->t3;
    s->C_t[m] = p[K::kC1x + m] + two * p[K::kC2x + m] * t + three * p[K::kC3x + m] * s->t2;
    s->Delta[m] = x[m] - s->C[m];
  }
  for (int axis = 0; axis < 3; ++axis) {
    s->angle_t[axis] = p[K::kOmega1 + 3 * axis] + two * p[K::kOmega2 + 3 * axis] * t;
  }
  // R = R_ω R_φ R_κ, the formulas of RotationFromOmegaPhiKappa (rotation.h;
  // a test pins the two together).
  T* R = s->R;
  R[0] = cp * ck;
  R[1] = -cp * sk;
  R[2] = sp;
  R[3] = co * sk + so * sp * ck;
  R[4] = co * ck - so * sp * sk;
  R[5] = -so * cp;
  R[6] = so * sk - co * sp * ck;
  R[7] = so * ck + co * sp * sk;
  R[8] = co * cp;
  s->u_phi[0] = Constant<T>(0.0);
  s->u_phi[1] = co;
  s->u_phi[2] = so;
  s->w[0] = s->angle_t[0] + s->angle_t[2] * R[2];
  s->w[1] = s->angle_t[1] * co + s->angle_t[2] * R[5];
  s->w[2] = s->angle_t[1] * so + s->angle_t[2] * R[8];
  const T* D = s->Delta;
  for (int i = 0; i < 3; ++i) s->d[i] = R[i] * D[0] + R[3 + i] * D[1] + R[6 + i] * D[2];
  // m0 = a × Δ, a = (R0, R3, R6).
  s->m0[0] = R[3] * D[2] - R[6] * D[1];
  s->m0[1] = R[6] * D[0] - R[0] * D[2];
  s->m0[2] = R[0] * D[1] - R[3] * D[0];
  // d/dt (a·Δ) = (w × a)·Δ − a·C_t = w·(a × Δ) − a·C_t.
  s->d0_t = s->w[0] * s->m0[0] + s->w[1] * s->m0[1] + s->w[2] * s->m0[2] -
            (R[0] * s->C_t[0] + R[3] * s->C_t[1] + R[6] * s->C_t[2]);
}

template <typename T>
void ComputeLineState(const T* p, const T* x, const T& t, LineState<T>* s) {
  using std::cos;
  using std::sin;
  const T t2 = t * t;
  const T omega = p[K::kOmega0] + p[K::kOmega1] * t + p[K::kOmega2] * t2;
  const T phi = p[K::kPhi0] + p[K::kPhi1] * t + p[K::kPhi2] * t2;
  const T kappa = p[K::kKappa0] + p[K::kKappa1] * t + p[K::kKappa2] * t2;
  FillLineState(p, x, t, sin(omega), cos(omega), sin(phi), cos(phi), sin(kappa), cos(kappa), s);
}

// Doubles: sin and cos of ω0 φ0 κ0 once per point, and those of
// ω(t) = ω0 + δ (φ, κ likewise) by the addition theorem with sin δ, cos δ
// from their Taylor series while |δ| <= 0.05 rad (truncation < 1e-17
// absolute): the Newton iteration then makes no trigonometric call (sincos
// was half of the time). Larger δ: std::sin, std::cos. Jets call sin and cos
// directly; the two agree to rounding.
struct AttitudeBase {
  double sin0[3], cos0[3];  // of ω0, φ0, κ0
};

void ComputeAttitudeBase(const double* p, AttitudeBase* base) {
  // Written out so that the compiler pairs each sin with its cos (sincos).
  const double omega0 = p[K::kOmega0], phi0 = p[K::kPhi0], kappa0 = p[K::kKappa0];
  base->sin0[0] = std::sin(omega0);
  base->cos0[0] = std::cos(omega0);
  base->sin0[1] = std::sin(phi0);
  base->cos0[1] = std::cos(phi0);
  base->sin0[2] = std::sin(kappa0);
  base->cos0[2] = std::cos(kappa0);
}

inline void SinCosAt(const AttitudeBase& base, const double* p, int axis, double t, double* s,
                     double* c) {
  const double delta = (p[K::kOmega1 + 3 * axis] + p[K::kOmega2 + 3 * axis] * t) * t;
  if (std::abs(delta) <= 0.05) {
    constexpr double k3 = -1.0 / 6.0, k5 = 1.0 / 120.0, k7 = -1.0 / 5040.0;
    constexpr double k2 = -0.5, k4 = 1.0 / 24.0, k6 = -1.0 / 720.0, k8 = 1.0 / 40320.0;
    const double d2 = delta * delta;
    const double sd = delta + delta * d2 * (k3 + d2 * (k5 + d2 * k7));
    const double cd = 1.0 + d2 * (k2 + d2 * (k4 + d2 * (k6 + d2 * k8)));
    *s = base.sin0[axis] * cd + base.cos0[axis] * sd;
    *c = base.cos0[axis] * cd - base.sin0[axis] * sd;
  } else {
    const double angle = p[K::kOmega0 + 3 * axis] + delta;
    *s = std::sin(angle);
    *c = std::cos(angle);
  }
}

void ComputeLineState(const double* p, const AttitudeBase& base, const double* x, double t,
                      LineState<double>* s) {
  double so, co, sp, cp, sk, ck;
  SinCosAt(base, p, 0, t, &so, &co);
  SinCosAt(base, p, 1, t, &sp, &cp);
  SinCosAt(base, p, 2, t, &sk, &ck);
  FillLineState(p, x, t, so, co, sp, cp, sk, ck, s);
}

// Every double evaluation goes through the same path, so that Project,
// Evaluate and ProjectAtTime<double> agree bit for bit.
void ComputeLineState(const double* p, const double* x, const double& t, LineState<double>* s) {
  AttitudeBase base;
  ComputeAttitudeBase(p, &base);
  ComputeLineState(p, base, x, t, s);
}

bool ParamsUsable(const double* p) {
  for (int q = 0; q < K::kNumParams; ++q) {
    if (!std::isfinite(p[q])) return false;
  }
  return p[K::kC] > 0.0 && p[K::kP] > 0.0 && p[K::kDt] != 0.0;
}

double MaxTime(const double* p) { return K::kMaxLinesFromCentre * std::abs(p[K::kDt]); }

// Newton's step is accepted as the last when it is below this: the error
// after it is ~(g_tt/2g_t)·step², far below rounding for any sane orbit.
double StepTolerance(const double* p, double t) {
  return 1e-9 * (std::abs(t) + std::abs(p[K::kDt]));
}

ScanTimeStatus FinishScanTime(const LineState<double>& s, double t, double* t_star) {
  *t_star = t;
  return s.d[2] < 0.0 ? ScanTimeStatus::kOk : ScanTimeStatus::kBehind;
}

}  // namespace

// ---------------------------------------------------------------------------
std::vector<ParamInfo> PushbroomKernel::Params() {
  const ParamScope img = ParamScope::kImage, cam = ParamScope::kCamera;
  return {
      {"C0x", "m", 0.0, true, "projection centre at t = 0, X", img},
      {"C0y", "m", 0.0, true, "projection centre at t = 0, Y", img},
      {"C0z", "m", 0.0, true, "projection centre at t = 0, Z", img},
      {"C1x", "m/s", 0.0, true, "velocity at t = 0, X", img},
      {"C1y", "m/s", 0.0, true, "velocity at t = 0, Y", img},
      {"C1z", "m/s", 0.0, true, "velocity at t = 0, Z", img},
      {"C2x", "m/s^2", 0.0, false, "quadratic orbit coefficient X (half the acceleration)", img},
      {"C2y", "m/s^2", 0.0, false, "quadratic orbit coefficient Y (half the acceleration)", img},
      {"C2z", "m/s^2", 0.0, false, "quadratic orbit coefficient Z (half the acceleration)", img},
      {"C3x", "m/s^3", 0.0, false, "cubic orbit coefficient X", img},
      {"C3y", "m/s^3", 0.0, false, "cubic orbit coefficient Y", img},
      {"C3z", "m/s^3", 0.0, false, "cubic orbit coefficient Z", img},
      {"omega0", "rad", 0.0, true, "roll omega at t = 0", img},
      {"omega1", "rad/s", 0.0, true, "roll rate", img},
      {"omega2", "rad/s^2", 0.0, false, "roll quadratic coefficient", img},
      {"phi0", "rad", 0.0, true, "pitch phi at t = 0", img},
      {"phi1", "rad/s", 0.0, true, "pitch rate", img},
      {"phi2", "rad/s^2", 0.0, false, "pitch quadratic coefficient", img},
      {"kappa0", "rad", 0.0, true, "yaw kappa at t = 0", img},
      {"kappa1", "rad/s", 0.0, true, "yaw rate", img},
      {"kappa2", "rad/s^2", 0.0, false, "yaw quadratic coefficient", img},
      {"c", "m", 1.0, false, "focal length (may be freed; never with p)", cam},
      {"p", "m", 1.0e-5, false, "detector pitch", cam},
      {"dt", "s", 1.0e-3, false, "line period (time per line)", cam},
      {"l_c", "px", 0.0, false, "centre line (t = 0)", cam},
      {"s_c", "px", 0.0, false, "centre sample (the detector on the optical axis)", cam},
  };
}

template <typename T>
bool PushbroomKernel::ProjectAtTime(const T* p, const T* x, const T& t, T* out) {
  LineState<T> s;
  ComputeLineState(p, x, t, &s);
  if (s.d[2] == Constant<T>(0.0) || p[kDt] == Constant<T>(0.0) || p[kP] == Constant<T>(0.0)) {
    return false;
  }
  out[0] = p[kLineC] + t / p[kDt];
  out[1] = p[kSampleC] - p[kC] * s.d[1] / (p[kP] * s.d[2]);
  return true;
}

namespace {

// t*(x) in T's arithmetic: solved in double, then Newton steps in T's
// arithmetic from the root, which carry the implicit derivatives of t*
// (after k steps exact to order 2^k − 1: one step for Jets, two for nested
// Jets, none for double); the value is kept at the double t*.
template <typename T>
bool ScanTimeInT(const T* p, const T* x, T* t_out) {
  double pd[K::kNumParams], xd[3];
  for (int q = 0; q < K::kNumParams; ++q) pd[q] = ScalarPart(p[q]);
  for (int i = 0; i < 3; ++i) xd[i] = ScalarPart(x[i]);
  double t_star;
  if (PushbroomModel::SolveScanTime(pd, Eigen::Vector3d(xd[0], xd[1], xd[2]), &t_star) !=
      ScanTimeStatus::kOk) {
    return false;
  }
  T t = Constant<T>(t_star);
  constexpr int kSteps = DerivativeOrder<T>::kValue;
  for (int k = 0; k < kSteps; ++k) {
    LineState<T> s;
    ComputeLineState(p, x, t, &s);
    if (s.d0_t == Constant<T>(0.0)) return false;
    const T step = s.d[0] / s.d0_t;
    t = t - (step - Constant<T>(ScalarPart(step)));
  }
  *t_out = t;
  return true;
}

// The ratio form's kernel for the generated reference: ξ(x) = d3(t*(x), x).
struct PushbroomRatioKernel : PushbroomKernel {
  static constexpr bool kHasRatio = true;
  template <typename T>
  static bool Denominator(const T* p, const T* x, T* xi) {
    T t;
    if (!ScanTimeInT(p, x, &t)) return false;
    LineState<T> s;
    ComputeLineState(p, x, t, &s);
    *xi = s.d[2];
    return true;
  }
};

}  // namespace

template <typename T>
bool PushbroomKernel::Project(const T* p, const T* x, T* out) {
  T t;
  if (!ScanTimeInT(p, x, &t)) return false;
  return ProjectAtTime(p, x, t, out);
}

template bool PushbroomKernel::Project<double>(const double*, const double*, double*);
template bool PushbroomKernel::ProjectAtTime<double>(const double*, const double*,
                                                     const double&, double*);
#define UNIAT_PUSHBROOM_INSTANTIATE(J)                                             \
  template bool PushbroomKernel::Project<J>(const J*, const J*, J*);               \
  template bool PushbroomKernel::ProjectAtTime<J>(const J*, const J*, const J&, J*);
using PushbroomJet3 = ceres::Jet<double, 3>;
using PushbroomJet29 = ceres::Jet<double, 3 + PushbroomKernel::kNumParams>;
using PushbroomJet2x3 = generated::Jet2<3>;
UNIAT_PUSHBROOM_INSTANTIATE(PushbroomJet3)
UNIAT_PUSHBROOM_INSTANTIATE(PushbroomJet29)
UNIAT_PUSHBROOM_INSTANTIATE(PushbroomJet2x3)
#undef UNIAT_PUSHBROOM_INSTANTIATE

// ---------------------------------------------------------------------------
std::string ScanTimeMessage(ScanTimeStatus status) {
  switch (status) {
    case ScanTimeStatus::kOk:
      return "";
    case ScanTimeStatus::kBadParams:
      return "invalid pushbroom parameters (need c > 0, p > 0, dt != 0, all finite)";
    case ScanTimeStatus::kNoRoot: {
      std::ostringstream s;
      s << "no image line within " << PushbroomKernel::kMaxLinesFromCentre
        << " lines of l_c sees the point";
      return s.str();
    }
    case ScanTimeStatus::kBehind:
      return "the point lies behind the sensor (the line that contains it looks away)";
  }
  return "unknown scan-time status";
}

namespace {

ScanTimeStatus SolveInBracket(const double* p, const AttitudeBase& base, const double* x,
                              double t_lo, double t_hi, double* t_star) {
  LineState<double> s;
  return SearchScanTimeInBracket(
      t_lo, t_hi,
      [&](double t) {
        ComputeLineState(p, base, x, t, &s);
        return ScanTimeValue{s.d[0], s.d0_t};
      },
      [&](double t) { return FinishScanTime(s, t, t_star); },
      [&](double t) { return StepTolerance(p, t); });
}

ScanTimeStatus Solve(const double* p, const AttitudeBase& base, const double* x,
                     double* t_star) {
  const double t_max = MaxTime(p);
  LineState<double> s;
  double t = 0.0;
  for (int iter = 0; iter < 20; ++iter) {
    ComputeLineState(p, base, x, t, &s);
    if (!(std::isfinite(s.d[0]) && std::isfinite(s.d0_t)) || s.d0_t == 0.0) break;
    const double step = s.d[0] / s.d0_t;
    const double t_next = t - step;
    if (!(std::abs(t_next) <= t_max)) break;
    if (std::abs(step) <= StepTolerance(p, t_next)) {
      // The error after this step is ~step²·|g_tt/2g_t|: rounding.
      return FinishScanTime(s, t_next, t_star);
    }
    t = t_next;
  }
  // Newton failed (flat d1, left the time range, or no convergence): search
  // outward from t = 0 in both directions, nearest first, for a sign change
  // of d1, then solve in that bracket.
  ComputeLineState(p, base, x, 0.0, &s);
  const double g0 = s.d[0];
  if (!std::isfinite(g0)) return ScanTimeStatus::kNoRoot;
  if (g0 == 0.0) return FinishScanTime(s, 0.0, t_star);
  double prev[2] = {0.0, 0.0}, g_prev[2] = {g0, g0};
  for (double h = 16.0 * std::abs(p[K::kDt]);; h *= 2.0) {
    const double span = std::min(h, t_max);
    for (int side = 0; side < 2; ++side) {
      const double tt = side == 0 ? span : -span;
      ComputeLineState(p, base, x, tt, &s);
      if (std::isfinite(s.d[0]) && (s.d[0] < 0.0) != (g_prev[side] < 0.0)) {
        return SolveInBracket(p, base, x, prev[side], tt, t_star);
      }
      prev[side] = tt;
      g_prev[side] = s.d[0];
    }
    if (span >= t_max) break;
  }
  return ScanTimeStatus::kNoRoot;
}

// Analytic second derivatives w.r.t. x at the root t of d[0] (see
// EvaluateAtTime). With z = (t, x): d_i = col_i·(x − C(t)), ∂²d_i/∂x² = 0,
// ∂²d_i/∂x∂t = col_i' = w × col_i, ∂²d_i/∂t² = col_i''·Δ − 2 col_i'·C_t −
// col_i·C_tt, col_i'' = w_t × col_i + w × col_i'. t*(x): t_xx = −(g_tx t_xᵀ
// + t_x g_txᵀ + g_tt t_x t_xᵀ)/g_t (g = d[0]); the sample through
// Q(x) = q(t*(x), x), q = d[1]/d[2]:
// Q_xx = q_xx + q_xt t_xᵀ + t_x q_xtᵀ + q_tt t_x t_xᵀ + q_t t_xx.
// The ratio form's denominator ξ(x) = d3(t*(x), x) (1-based, as the header):
// ξ_x = n + d3_t t_x, ξ_xx = n_t t_xᵀ + t_x n_tᵀ + d3_tt t_x t_xᵀ + d3_t t_xx.
void SecondDerivatives(const double* p, const LineState<double>& s, double t, double q,
                       const Eigen::Vector3d& t_x, Eigen::Matrix3d* t_xx,
                       Eigen::Matrix3d* Q_xx, Eigen::RowVector3d* xi_x,
                       Eigen::Matrix3d* xi_xx) {
  const double* R = s.R;
  const Eigen::Vector3d col[3] = {Eigen::Vector3d(R[0], R[3], R[6]),
                                  Eigen::Vector3d(R[1], R[4], R[7]),
                                  Eigen::Vector3d(R[2], R[5], R[8])};
  const Eigen::Vector3d Delta(s.Delta[0], s.Delta[1], s.Delta[2]);
  const Eigen::Vector3d C_t(s.C_t[0], s.C_t[1], s.C_t[2]);
  Eigen::Vector3d C_tt;
  for (int m = 0; m < 3; ++m) C_tt[m] = 2.0 * p[K::kC2x + m] + 6.0 * p[K::kC3x + m] * t;
  const Eigen::Vector3d w(s.w[0], s.w[1], s.w[2]);
  const Eigen::Vector3d u_phi(0.0, s.u_phi[1], s.u_phi[2]);
  const double omega_t = s.angle_t[0], phi_t = s.angle_t[1], kappa_t = s.angle_t[2];
  const double omega_tt = 2.0 * p[K::kOmega2], phi_tt = 2.0 * p[K::kPhi2],
               kappa_tt = 2.0 * p[K::kKappa2];
  // w = ω_t e1 + φ_t u_φ + κ_t n, u_φ' = ω_t e1 × u_φ, n' = w × n.
  const Eigen::Vector3d u_phi_t = omega_t * Eigen::Vector3d::UnitX().cross(u_phi);
  const Eigen::Vector3d n_t = w.cross(col[2]);
  const Eigen::Vector3d w_t = omega_tt * Eigen::Vector3d::UnitX() + phi_tt * u_phi +
                              phi_t * u_phi_t + kappa_tt * col[2] + kappa_t * n_t;
  Eigen::Vector3d col_t[3];
  double d_t[3], d_tt[3];
  for (int i = 0; i < 3; ++i) {
    col_t[i] = w.cross(col[i]);
    const Eigen::Vector3d col_tt = w_t.cross(col[i]) + w.cross(col_t[i]);
    d_t[i] = col_t[i].dot(Delta) - col[i].dot(C_t);
    d_tt[i] = col_tt.dot(Delta) - 2.0 * col_t[i].dot(C_t) - col[i].dot(C_tt);
  }
  const double g_t = d_t[0];
  *t_xx = -(col_t[0] * t_x.transpose() + t_x * col_t[0].transpose() +
            d_tt[0] * t_x * t_x.transpose()) /
          g_t;
  const double d2 = s.d[2];
  const Eigen::Vector3d q_x = (col[1] - q * col[2]) / d2;
  const double q_t = (d_t[1] - q * d_t[2]) / d2;
  const Eigen::Matrix3d q_xx = -(q_x * col[2].transpose() + col[2] * q_x.transpose()) / d2;
  const Eigen::Vector3d q_xt = (col_t[1] - q * col_t[2] - q_x * d_t[2] - col[2] * q_t) / d2;
  const double q_tt = (d_tt[1] - q * d_tt[2] - 2.0 * q_t * d_t[2]) / d2;
  *Q_xx = q_xx + q_xt * t_x.transpose() + t_x * q_xt.transpose() +
          q_tt * t_x * t_x.transpose() + q_t * *t_xx;
  *xi_x = (col[2] + d_t[2] * t_x).transpose();
  *xi_xx = col_t[2] * t_x.transpose() + t_x * col_t[2].transpose() +
           d_tt[2] * t_x * t_x.transpose() + d_t[2] * *t_xx;
}

bool EvaluateAtTime(const double* p, const AttitudeBase& base, const double* x, double t,
                    Order order, bool ratio_form, TakingDerivatives* d,
                    ScanTimeDerivatives* t_d) {
  LineState<double> s;
  ComputeLineState(p, base, x, t, &s);
  if (s.d[2] == 0.0) return false;
  const double c = p[K::kC], pitch = p[K::kP], dt = p[K::kDt];
  d->xp[0] = p[K::kLineC] + t / dt;
  d->xp[1] = p[K::kSampleC] - c * s.d[1] / (pitch * s.d[2]);  // as ProjectAtTime
  if (t_d != nullptr) t_d->t_star = t;
  if (order == Order::kValue) return true;
  if (s.d0_t == 0.0) return false;
  const double q = s.d[1] / s.d[2];
  const double c_over_p = c / pitch;

  const double* R = s.R;
  const Eigen::Vector3d a(R[0], R[3], R[6]), b(R[1], R[4], R[7]), n(R[2], R[5], R[8]);
  const Eigen::Vector3d Delta(s.Delta[0], s.Delta[1], s.Delta[2]), w(s.w[0], s.w[1], s.w[2]);
  const Eigen::Vector3d C_t(s.C_t[0], s.C_t[1], s.C_t[2]);
  const Eigen::Vector3d m0(s.m0[0], s.m0[1], s.m0[2]);
  const Eigen::Vector3d u[3] = {Eigen::Vector3d::UnitX(),
                                Eigen::Vector3d(0.0, s.u_phi[1], s.u_phi[2]), n};
  // q = d[1]/d[2]; along a direction z with partials e_z of d[1] − q·d[2]:
  // dq/dz = (e_z + β·t_z)/d[2], β = ∂(d[1] − q·d[2])/∂t.
  const Eigen::Vector3d e = b - q * n;        // ∂(d1 − q d2)/∂x
  const Eigen::Vector3d mu = e.cross(Delta);  // ∂(d1 − q d2)/∂θ = u_θ·mu
  const double beta = w.dot(mu) - e.dot(C_t);
  const double inv_g_t = 1.0 / s.d0_t;
  const double ds_de = -c_over_p / s.d[2];  // ∂s/∂(d1 − q d2) at fixed d2

  // Point.
  const Eigen::RowVector3d t_x = -inv_g_t * a.transpose();
  d->F_x.row(0) = t_x / dt;
  d->F_x.row(1) = ds_de * (e.transpose() + beta * t_x);

  // Parameters, into the row-major 2 × 26 storage of F_p directly (this is
  // the universal residual's per-observation cost).
  d->F_p.resize(2, K::kNumParams);
  double* F_line = d->F_p.data();
  double* F_sample = F_line + K::kNumParams;
  double t_p[K::kNumParams];
  const double inv_dt = 1.0 / dt;
  const double tk[4] = {1.0, t, s.t2, s.t3};
  for (int k = 0; k < 4; ++k) {
    for (int m = 0; m < 3; ++m) {
      const int col = K::kC0x + 3 * k + m;
      // ∂Δ/∂Ck_m = −t^k e_m.
      t_p[col] = tk[k] * a[m] * inv_g_t;
      F_line[col] = t_p[col] * inv_dt;
      F_sample[col] = ds_de * (-tk[k] * e[m] + beta * t_p[col]);
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    const double dg = u[axis].dot(m0);  // ∂d1/∂θ (θ = ω, φ, κ)
    const double de = u[axis].dot(mu);
    for (int j = 0; j < 3; ++j) {
      const int col = K::kOmega0 + 3 * axis + j;
      t_p[col] = -tk[j] * dg * inv_g_t;
      F_line[col] = t_p[col] * inv_dt;
      F_sample[col] = ds_de * (tk[j] * de + beta * t_p[col]);
    }
  }
  for (int col = K::kC; col < K::kNumParams; ++col) {
    t_p[col] = 0.0;
    F_line[col] = 0.0;
    F_sample[col] = 0.0;
  }
  F_line[K::kDt] = -t * inv_dt * inv_dt;
  F_line[K::kLineC] = 1.0;
  F_sample[K::kC] = -q / pitch;
  F_sample[K::kP] = c_over_p * q / pitch;
  F_sample[K::kSampleC] = 1.0;
  d->has_ratio = ratio_form;
  d->xi = 1.0;
  d->xi_x.setZero();
  d->xi_xx.setZero();
  if (t_d != nullptr) {
    t_d->t_x = t_x;
    for (int col = 0; col < K::kNumParams; ++col) t_d->t_p[col] = t_p[col];
  }
  // The implicit variable τ = t for segment tables (model.h).
  d->has_tau = true;
  d->tau = t;
  d->tau_x = t_x;
  if (order == Order::kFirst) return true;

  Eigen::Matrix3d t_xx, Q_xx, xi_xx;
  Eigen::RowVector3d xi_x;
  SecondDerivatives(p, s, t, q, t_x.transpose(), &t_xx, &Q_xx, &xi_x, &xi_xx);
  d->F_xx[0] = t_xx / dt;
  d->F_xx[1] = -c_over_p * Q_xx;
  if (ratio_form) {
    // R_F[k] = F_xx[k] + (F_x[k]ᵀ ξ_x + ξ_xᵀ F_x[k])/ξ (model.h).
    d->xi = s.d[2];
    d->xi_x = xi_x;
    d->xi_xx = xi_xx;
    for (int k = 0; k < 2; ++k) {
      const Eigen::Matrix3d sym = d->F_x.row(k).transpose() * xi_x;
      d->R_F[k] = d->F_xx[k] + (sym + sym.transpose()) / d->xi;
    }
  } else {
    d->R_F = d->F_xx;
  }
  d->tau_xx = t_xx;
  if (t_d != nullptr) t_d->t_xx = t_xx;
  return true;
}

}  // namespace

ScanTimeStatus PushbroomModel::SolveScanTimeInBracket(const double* p, const Eigen::Vector3d& x,
                                                      double t_lo, double t_hi,
                                                      double* t_star) {
  if (!ParamsUsable(p)) return ScanTimeStatus::kBadParams;
  AttitudeBase base;
  ComputeAttitudeBase(p, &base);
  return SolveInBracket(p, base, x.data(), t_lo, t_hi, t_star);
}

ScanTimeStatus PushbroomModel::SolveScanTime(const double* p, const Eigen::Vector3d& x,
                                             double* t_star) {
  if (!ParamsUsable(p)) return ScanTimeStatus::kBadParams;
  AttitudeBase base;
  ComputeAttitudeBase(p, &base);
  return Solve(p, base, x.data(), t_star);
}

std::string PushbroomModel::WhyNotProjected(const double* params, const Eigen::Vector3d& x) {
  double t;
  const ScanTimeStatus status = SolveScanTime(params, x, &t);
  if (status != ScanTimeStatus::kOk) return ScanTimeMessage(status);
  double out[2];
  if (!PushbroomKernel::ProjectAtTime(params, x.data(), t, out)) {
    return "the point lies in the sensor's focal plane at its scan time";
  }
  return "";
}

// ---------------------------------------------------------------------------
PushbroomModel::PushbroomModel(bool ratio_form)
    : info_(Kernel::Params()), ratio_form_(ratio_form) {}

bool PushbroomModel::Project(const double* p, const Eigen::Vector3d& x,
                             Eigen::Vector2d* out) const {
  if (!ParamsUsable(p)) return false;
  AttitudeBase base;
  ComputeAttitudeBase(p, &base);
  double t;
  if (Solve(p, base, x.data(), &t) != ScanTimeStatus::kOk) return false;
  LineState<double> s;
  ComputeLineState(p, base, x.data(), t, &s);
  if (s.d[2] == 0.0) return false;
  (*out)[0] = p[K::kLineC] + t / p[K::kDt];
  (*out)[1] = p[K::kSampleC] - p[K::kC] * s.d[1] / (p[K::kP] * s.d[2]);  // as ProjectAtTime
  return true;
}

bool PushbroomModel::EvaluateAtScanTime(const double* p, const Eigen::Vector3d& x, double t,
                                        Order order, TakingDerivatives* d,
                                        ScanTimeDerivatives* t_d, bool ratio_form) {
  if (!ParamsUsable(p)) return false;
  AttitudeBase base;
  ComputeAttitudeBase(p, &base);
  return EvaluateAtTime(p, base, x.data(), t, order, ratio_form, d, t_d);
}

bool PushbroomModel::EvaluateWithScanTime(const double* p, const Eigen::Vector3d& x,
                                          Order order, TakingDerivatives* d,
                                          ScanTimeDerivatives* t_d, bool ratio_form) {
  if (!ParamsUsable(p)) return false;
  AttitudeBase base;
  ComputeAttitudeBase(p, &base);
  double t;
  if (Solve(p, base, x.data(), &t) != ScanTimeStatus::kOk) return false;
  return EvaluateAtTime(p, base, x.data(), t, order, ratio_form, d, t_d);
}

bool PushbroomModel::Evaluate(const double* params, const Eigen::Vector3d& x, Order order,
                              TakingDerivatives* d) const {
  return EvaluateWithScanTime(params, x, order, d, nullptr, ratio_form_);
}

bool PushbroomModel::EvaluateAtTau(const double* params, const Eigen::Vector3d& x, double tau,
                                   Order order, TakingDerivatives* d) const {
  if (order == Order::kSecond) return false;
  return EvaluateAtScanTime(params, x, tau, order, d, nullptr, ratio_form_);
}

bool PushbroomModel::EvaluateAutodiff(const double* params, const Eigen::Vector3d& x,
                                      Order order, TakingDerivatives* d) const {
  if (ratio_form_) {
    return GeneratedTakingModel<PushbroomRatioKernel>::EvaluateGenerated(params, x, order, d);
  }
  return GeneratedTakingModel<PushbroomKernel>::EvaluateGenerated(params, x, order, d);
}

bool PushbroomModel::ProjectionCentre(const double* params, Eigen::Vector3d* eye,
                                      ParamJacobian<3>* eye_p) const {
  *eye = Eigen::Vector3d(params[K::kC0x], params[K::kC0y], params[K::kC0z]);
  if (eye_p != nullptr) {
    eye_p->setZero(3, K::kNumParams);
    for (int m = 0; m < 3; ++m) (*eye_p)(m, K::kC0x + m) = 1.0;
  }
  return true;
}

bool PushbroomModel::SetProjectionCentre(double* params, const Eigen::Vector3d& eye) const {
  for (int m = 0; m < 3; ++m) params[K::kC0x + m] = eye[m];
  return true;
}

bool PushbroomModel::InFront(const double* params, const Eigen::Vector3d& x) const {
  double t;
  return SolveScanTime(params, x, &t) == ScanTimeStatus::kOk;
}

bool CheckLineSensorParams(const std::string& model, const std::vector<ParamInfo>& info,
                           const double* p, int c, int pitch, int dt, std::string* error) {
  for (size_t q = 0; q < info.size(); ++q) {
    if (!std::isfinite(p[q])) {
      *error = model + " parameter " + info[q].name + " is not finite";
      return false;
    }
  }
  const auto number = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  if (!(p[c] > 0.0)) {
    *error = "focal length c must be > 0, got " + number(p[c]);
    return false;
  }
  if (!(p[pitch] > 0.0)) {
    *error = "detector pitch p must be > 0, got " + number(p[pitch]);
    return false;
  }
  if (p[dt] == 0.0) {
    *error = "line period dt must not be 0";
    return false;
  }
  return true;
}

bool PushbroomModel::CheckParams(const double* p, std::string* error) const {
  return CheckLineSensorParams(Kernel::kName, info_, p, K::kC, K::kP, K::kDt, error);
}

bool PushbroomModel::ImageToGround(const double* p, double line, double sample, double Z,
                                   Eigen::Vector3d* x) {
  if (!ParamsUsable(p)) return false;
  const double t = (line - p[K::kLineC]) * p[K::kDt];
  LineState<double> s;
  const double origin[3] = {0.0, 0.0, 0.0};
  ComputeLineState(p, origin, t, &s);
  const double* R = s.R;
  // v = R·(0, (s − s_c)·p, −c).
  const double y = (sample - p[K::kSampleC]) * p[K::kP], c = p[K::kC];
  const Eigen::Vector3d v(R[1] * y - R[2] * c, R[4] * y - R[5] * c, R[7] * y - R[8] * c);
  if (v[2] == 0.0) return false;
  const double lambda = (Z - s.C[2]) / v[2];
  if (!(lambda > 0.0)) return false;
  *x = Eigen::Vector3d(s.C[0], s.C[1], s.C[2]) + lambda * v;
  return true;
}

}  // namespace uniat::models
