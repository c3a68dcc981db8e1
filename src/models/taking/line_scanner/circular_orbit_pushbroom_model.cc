#include "models/taking/line_scanner/circular_orbit_pushbroom_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Geometry>
#include <ceres/jet.h>

#include "models/generated_model.h"
#include "models/scalar.h"
#include "models/taking/line_scanner/scan_time_search.h"

namespace uniat::models {
namespace {

using K = CircularOrbitPushbroomKernel;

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

template <typename T>
void Cross(const T* a, const T* b, T* out) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}
template <typename T>
T Dot(const T* a, const T* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// The orbit and line geometry at scan time t (0-based: d[0] = d1 of the
// header). R = O·A row-major; w the angular velocity (earth-fixed, rad/s),
// dR/dt = [w]× R. The orbit's unit vectors and the attitude's pieces are
// kept for the analytic derivatives.
template <typename T>
struct LineState {
  T C[3], C_t[3];  // C(t) (m), dC/dt (m/s), earth-fixed
  T R[9];          // R(t), row-major
  T w[3];          // angular velocity (rad/s)
  T Delta[3];      // x − C(t)
  T d[3];          // R(t)ᵀ (x − C(t))
  T d0_t;          // ∂d[0]/∂t at fixed x and parameters
  T r_e[3], t_e[3], h_e[3], n_e[3];  // r̂, t̂, ĥ, n̂ turned into the earth-fixed frame
  T w_O[3];        // angular velocity of the orbital frame O (rad/s)
  T w_A[3];        // angular velocity of A in the orbital frame (rad/s)
  T A_e3[3];       // A e3 (orbital frame)
  T so, co;        // sin, cos of ω(t)
  T O[9];          // orbital frame, row-major, columns t̂ ĥ r̂ (earth-fixed)
};

// The angles whose sines and cosines the geometry needs, in this order:
// incl, lon_node, u(t), θ(t), ω(t), φ(t), κ(t).
enum Angle { kAngleIncl = 0, kAngleNode, kAngleU, kAngleTheta, kAngleOmega, kAnglePhi,
             kAngleKappa, kNumAngles };

// Everything from the sines sn[] and cosines cs[] of those angles.
template <typename T>
void FillLineState(const T* p, const T* x, const T& t, const T* sn, const T* cs,
                   LineState<T>* s) {
  const T si = sn[kAngleIncl], ci = cs[kAngleIncl];
  const T sO = sn[kAngleNode], cO = cs[kAngleNode];
  const T su = sn[kAngleU], cu = cs[kAngleU];
  const T sth = sn[kAngleTheta], cth = cs[kAngleTheta];
  const T n[3] = {cO, sO, Constant<T>(0.0)};
  const T m[3] = {-sO * ci, cO * ci, si};
  const T h[3] = {sO * si, -cO * si, ci};
  T r_hat[3], t_hat[3];
  for (int k = 0; k < 3; ++k) {
    r_hat[k] = cu * n[k] + su * m[k];
    t_hat[k] = -su * n[k] + cu * m[k];
  }
  // Rz(−θ)·v = (cθ v0 + sθ v1, −sθ v0 + cθ v1, v2).
  auto rotate = [&](const T* v, T* out) {
    out[0] = cth * v[0] + sth * v[1];
    out[1] = -sth * v[0] + cth * v[1];
    out[2] = v[2];
  };
  rotate(r_hat, s->r_e);
  rotate(t_hat, s->t_e);
  rotate(h, s->h_e);
  rotate(n, s->n_e);
  const T radius = p[K::kRadius], omega_e = p[K::kOmegaE], u_rate = p[K::kURate];
  T* O = s->O;
  for (int k = 0; k < 3; ++k) {
    s->C[k] = radius * s->r_e[k];
    O[3 * k + 0] = s->t_e[k];
    O[3 * k + 1] = s->h_e[k];
    O[3 * k + 2] = s->r_e[k];
    s->w_O[k] = u_rate * s->h_e[k];
    // Ċ = r·u̇·Rz t̂ − ω_E ẑ × C (added below), ẑ × C = (−C1, C0, 0).
    s->C_t[k] = radius * u_rate * s->t_e[k];
  }
  s->w_O[2] -= omega_e;
  s->C_t[0] += omega_e * s->C[1];
  s->C_t[1] -= omega_e * s->C[0];

  const T so = sn[kAngleOmega], co = cs[kAngleOmega], sp = sn[kAnglePhi], cp = cs[kAnglePhi];
  const T sk = sn[kAngleKappa], ck = cs[kAngleKappa];
  s->so = so;
  s->co = co;
  // A = R_ω R_φ R_κ (the formulas of RotationFromOmegaPhiKappa, rotation.h;
  // the test compares R with it).
  T A[9];
  A[0] = cp * ck;
  A[1] = -cp * sk;
  A[2] = sp;
  A[3] = co * sk + so * sp * ck;
  A[4] = co * ck - so * sp * sk;
  A[5] = -so * cp;
  A[6] = so * sk - co * sp * ck;
  A[7] = so * ck + co * sp * sk;
  A[8] = co * cp;
  for (int i = 0; i < 3; ++i) {
    s->A_e3[i] = A[3 * i + 2];
    for (int j = 0; j < 3; ++j) {
      s->R[3 * i + j] = O[3 * i] * A[j] + O[3 * i + 1] * A[3 + j] + O[3 * i + 2] * A[6 + j];
    }
  }
  // Angular velocity of A in the orbital frame: ω̇ e1 + φ̇ R_ω e2 + κ̇ A e3,
  // R_ω e2 = (0, cos ω, sin ω); into the earth-fixed frame by O.
  s->w_A[0] = p[K::kOmega1] + p[K::kKappa1] * A[2];
  s->w_A[1] = p[K::kPhi1] * co + p[K::kKappa1] * A[5];
  s->w_A[2] = p[K::kPhi1] * so + p[K::kKappa1] * A[8];
  for (int k = 0; k < 3; ++k) {
    s->w[k] = s->w_O[k] + O[3 * k] * s->w_A[0] + O[3 * k + 1] * s->w_A[1] +
              O[3 * k + 2] * s->w_A[2];
    s->Delta[k] = x[k] - s->C[k];
  }
  const T* R = s->R;
  const T* D = s->Delta;
  for (int i = 0; i < 3; ++i) s->d[i] = R[i] * D[0] + R[3 + i] * D[1] + R[6 + i] * D[2];
  // d/dt (a·Δ) = w·(a × Δ) − a·Ċ, a = first column of R.
  const T a[3] = {R[0], R[3], R[6]};
  T m0[3];
  Cross(a, D, m0);
  s->d0_t = Dot(s->w, m0) - Dot(a, s->C_t);
}

// The angles at t: value at t = 0 and rate (all linear in t).
template <typename T>
void AnglesAt(const T* p, const T& t, T* angle) {
  angle[kAngleIncl] = p[K::kIncl];
  angle[kAngleNode] = p[K::kLonNode];
  angle[kAngleU] = p[K::kU0] + p[K::kURate] * t;
  angle[kAngleTheta] = p[K::kOmegaE] * t;
  angle[kAngleOmega] = p[K::kOmega0] + p[K::kOmega1] * t;
  angle[kAnglePhi] = p[K::kPhi0] + p[K::kPhi1] * t;
  angle[kAngleKappa] = p[K::kKappa0] + p[K::kKappa1] * t;
}

// Jets: sin and cos directly.
template <typename T>
void ComputeLineState(const T* p, const T* x, const T& t, LineState<T>* s) {
  using std::cos;
  using std::sin;
  T angle[kNumAngles], sn[kNumAngles], cs[kNumAngles];
  AnglesAt(p, t, angle);
  for (int k = 0; k < kNumAngles; ++k) {
    sn[k] = sin(angle[k]);
    cs[k] = cos(angle[k]);
  }
  FillLineState(p, x, t, sn, cs, s);
}

// Doubles: sines and cosines of the angles at t = 0 once per point, those at
// t by the addition theorem with sin δ, cos δ of the increment δ = rate·t
// from their Taylor series while |δ| <= 0.05 rad (truncation < 1e-17), as
// the pushbroom does: the Newton iteration then makes no trigonometric call
// over a scene. Larger δ: std::sin, std::cos. Jets and doubles agree to
// rounding.
struct TrigBase {
  double sin0[kNumAngles], cos0[kNumAngles], rate[kNumAngles];
};

void ComputeTrigBase(const double* p, TrigBase* base) {
  double angle0[kNumAngles];
  AnglesAt(p, 0.0, angle0);
  const double rate[kNumAngles] = {0.0, 0.0, p[K::kURate], p[K::kOmegaE], p[K::kOmega1],
                                   p[K::kPhi1], p[K::kKappa1]};
  for (int k = 0; k < kNumAngles; ++k) {
    base->sin0[k] = std::sin(angle0[k]);
    base->cos0[k] = std::cos(angle0[k]);
    base->rate[k] = rate[k];
  }
}

void ComputeLineState(const double* p, const TrigBase& base, const double* x, double t,
                      LineState<double>* s) {
  double sn[kNumAngles], cs[kNumAngles];
  for (int k = 0; k < kNumAngles; ++k) {
    const double delta = base.rate[k] * t;
    if (delta == 0.0) {
      sn[k] = base.sin0[k];
      cs[k] = base.cos0[k];
    } else if (std::abs(delta) <= 0.05) {
      constexpr double k3 = -1.0 / 6.0, k5 = 1.0 / 120.0, k7 = -1.0 / 5040.0;
      constexpr double k2 = -0.5, k4 = 1.0 / 24.0, k6 = -1.0 / 720.0, k8 = 1.0 / 40320.0;
      const double d2 = delta * delta;
      const double sd = delta + delta * d2 * (k3 + d2 * (k5 + d2 * k7));
      const double cd = 1.0 + d2 * (k2 + d2 * (k4 + d2 * (k6 + d2 * k8)));
      sn[k] = base.sin0[k] * cd + base.cos0[k] * sd;
      cs[k] = base.cos0[k] * cd - base.sin0[k] * sd;
    } else {
      double angle[kNumAngles];
      AnglesAt(p, t, angle);
      sn[k] = std::sin(angle[k]);
      cs[k] = std::cos(angle[k]);
    }
  }
  FillLineState(p, x, t, sn, cs, s);
}

// Every double evaluation goes through the same path, so that Project,
// Evaluate and ProjectAtTime<double> agree bit for bit.
void ComputeLineState(const double* p, const double* x, const double& t, LineState<double>* s) {
  TrigBase base;
  ComputeTrigBase(p, &base);
  ComputeLineState(p, base, x, t, s);
}

bool ParamsUsable(const double* p) {
  for (int q = 0; q < K::kNumParams; ++q) {
    if (!std::isfinite(p[q])) return false;
  }
  return p[K::kRadius] > 0.0 && p[K::kC] > 0.0 && p[K::kP] > 0.0 && p[K::kDt] != 0.0;
}

// As the pushbroom: the error after a step below this is ~(g_tt/2g_t)·step².
double StepTolerance(const double* p, double t) {
  return 1e-9 * (std::abs(t) + std::abs(p[K::kDt]));
}

// Whether the sight line from C(t) to x passes within kOcclusionRadius of
// the earth's centre (the earth hides x, or x lies inside it).
bool Occluded(const LineState<double>& s) {
  const Eigen::Vector3d C(s.C[0], s.C[1], s.C[2]), D(s.Delta[0], s.Delta[1], s.Delta[2]);
  const double dd = D.squaredNorm();
  const double lambda = dd > 0.0 ? std::clamp(-C.dot(D) / dd, 0.0, 1.0) : 0.0;
  return (C + lambda * D).norm() < CircularOrbitPushbroomModel::kOcclusionRadius;
}

ScanTimeStatus FinishScanTime(const LineState<double>& s, double t, double* t_star) {
  *t_star = t;
  return (s.d[2] < 0.0 && !Occluded(s)) ? ScanTimeStatus::kOk : ScanTimeStatus::kBehind;
}

ScanTimeStatus SolveInBracket(const double* p, const TrigBase& base, const double* x,
                              double t_lo, double t_hi, double* t_star, LineState<double>& s) {
  return SearchScanTimeInBracket(
      t_lo, t_hi,
      [&](double t) {
        ComputeLineState(p, base, x, t, &s);
        return ScanTimeValue{s.d[0], s.d0_t};
      },
      [&](double t) { return FinishScanTime(s, t, t_star); },
      [&](double t) { return StepTolerance(p, t); });
}

// t* and the state at t* in *s (kOk or kBehind).
ScanTimeStatus Solve(const double* p, const TrigBase& base, const double* x, double* t_star,
                     LineState<double>& s) {
  const double t_max = CircularOrbitPushbroomModel::MaxScanTime(p);
  double t = 0.0;
  for (int iter = 0; iter < 20; ++iter) {
    ComputeLineState(p, base, x, t, &s);
    if (!(std::isfinite(s.d[0]) && std::isfinite(s.d0_t)) || s.d0_t == 0.0) break;
    const double step = s.d[0] / s.d0_t;
    const double t_next = t - step;
    if (!(std::abs(t_next) <= t_max)) break;
    if (std::abs(step) <= StepTolerance(p, t_next)) {
      ComputeLineState(p, base, x, t_next, &s);
      return FinishScanTime(s, t_next, t_star);
    }
    t = t_next;
  }
  // Newton failed: search outward from t = 0, nearest first, for a sign
  // change of d1, then solve in that bracket.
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
        return SolveInBracket(p, base, x, prev[side], tt, t_star, s);
      }
      prev[side] = tt;
      g_prev[side] = s.d[0];
    }
    if (span >= t_max) break;
  }
  return ScanTimeStatus::kNoRoot;
}

ScanTimeStatus Solve(const double* p, const double* x, double* t_star) {
  TrigBase base;
  ComputeTrigBase(p, &base);
  LineState<double> s;
  return Solve(p, base, x, t_star, s);
}

// t*(x) in T's arithmetic: solved in double, then Newton steps in T's
// arithmetic from the root carry its implicit derivatives (k steps: exact
// to order 2^k − 1); the value stays the double t*.
template <typename T>
bool ScanTimeInT(const T* p, const T* x, T* t_out) {
  double pd[K::kNumParams], xd[3];
  for (int q = 0; q < K::kNumParams; ++q) pd[q] = ScalarPart(p[q]);
  for (int i = 0; i < 3; ++i) xd[i] = ScalarPart(x[i]);
  if (!ParamsUsable(pd)) return false;
  double t_star;
  if (Solve(pd, xd, &t_star) != ScanTimeStatus::kOk) return false;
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

using Vec3 = Eigen::Vector3d;
inline Vec3 V(const double* v) { return Vec3(v[0], v[1], v[2]); }

// Analytic value and derivatives at the root t of d[0] (the model's
// Evaluate). Every parameter θ moves R by a rotation [v_θ]× R and C by
// C_θ (earth-fixed), so with a, b, n the columns of R, m0 = a × Δ,
// e = b − q n (q = d[1]/d[2]) and mu = e × Δ:
//   ∂d[0]/∂θ = v_θ·m0 − a·C_θ,  ∂(d[1] − q d[2])/∂θ = v_θ·mu − e·C_θ,
//   t_θ = −∂d[0]/∂θ / g_t,  ℓ_θ = t_θ/Δt,
//   s_θ = −(c/p)/d[2] · (∂(d[1] − q d[2])/∂θ + β t_θ),  β = w·mu − e·Ċ
// (the pushbroom's formulas, pushbroom_model.cc). The generators:
//   r: v = 0, C_θ = r̂;  incl: v = n̂, C_θ = n̂ × C;  lon_node: v = ẑ,
//   C_θ = ẑ × C;  u0: v = ĥ, C_θ = r t̂;  u_rate: t × (those of u0);
//   omega_e: v = −t ẑ, C_θ = −t ẑ × C;  ω: v = O e1 = t̂;
//   φ: v = O (0, cos ω, sin ω);  κ: v = R e3 = n;  their rates: t × those
// (n̂, ĥ, r̂, t̂ earth-fixed at t). Second derivatives w.r.t. x as the
// pushbroom's, with this orbit's C̈ and ẇ:
//   C̈ = −r u̇² r̂ − 2 r u̇ ω_E ẑ × t̂ + ω_E² ẑ × (ẑ × C)
//   ẇ = u̇ (−ω_E ẑ × ĥ) + w_O × (O w_A) + O ẇ_A,
//   ẇ_A = ω1 φ1 (0, −sin ω, cos ω) + κ1 w_A × (A e3).
bool EvaluateAtTime(const double* p, const LineState<double>& s, double t, Order order,
                    TakingDerivatives* d) {
  if (s.d[2] == 0.0) return false;
  const double c = p[K::kC], pitch = p[K::kP], dt = p[K::kDt];
  d->xp[0] = p[K::kLineC] + t / dt;
  d->xp[1] = p[K::kSampleC] - c * s.d[1] / (pitch * s.d[2]);  // as ProjectAtTime
  if (order == Order::kValue) return true;
  if (s.d0_t == 0.0) return false;
  const double q = s.d[1] / s.d[2];
  const double c_over_p = c / pitch;
  const double* R = s.R;
  const Vec3 a(R[0], R[3], R[6]), b(R[1], R[4], R[7]), n(R[2], R[5], R[8]);
  const Vec3 Delta = V(s.Delta), w = V(s.w), C = V(s.C), C_t = V(s.C_t);
  const Vec3 m0 = a.cross(Delta);
  const Vec3 e = b - q * n;
  const Vec3 mu = e.cross(Delta);
  const double beta = w.dot(mu) - e.dot(C_t);
  const double inv_g_t = 1.0 / s.d0_t;
  const double ds_de = -c_over_p / s.d[2];
  const double inv_dt = 1.0 / dt;

  const Eigen::RowVector3d t_x = -inv_g_t * a.transpose();
  d->F_x.row(0) = t_x * inv_dt;
  d->F_x.row(1) = ds_de * (e.transpose() + beta * t_x);
  // The implicit variable τ = t for segment tables (model.h).
  d->has_tau = true;
  d->tau = t;
  d->tau_x = t_x;

  d->F_p.setZero(2, K::kNumParams);
  auto column = [&](int col, const Vec3& v, const Vec3& C_theta) {
    const double dg = v.dot(m0) - a.dot(C_theta);
    const double de = v.dot(mu) - e.dot(C_theta);
    const double t_theta = -dg * inv_g_t;
    d->F_p(0, col) = t_theta * inv_dt;
    d->F_p(1, col) = ds_de * (de + beta * t_theta);
  };
  const Vec3 z = Vec3::UnitZ(), r_e = V(s.r_e), t_e = V(s.t_e), h_e = V(s.h_e), n_e = V(s.n_e);
  const double radius = p[K::kRadius];
  column(K::kRadius, Vec3::Zero(), r_e);
  column(K::kIncl, n_e, n_e.cross(C));
  column(K::kLonNode, z, z.cross(C));
  column(K::kU0, h_e, radius * t_e);
  column(K::kURate, t * h_e, t * radius * t_e);
  column(K::kOmegaE, -t * z, -t * z.cross(C));
  const Vec3 v_phi = s.co * h_e + s.so * r_e;  // O (0, cos ω, sin ω)
  column(K::kOmega0, t_e, Vec3::Zero());
  column(K::kOmega1, t * t_e, Vec3::Zero());
  column(K::kPhi0, v_phi, Vec3::Zero());
  column(K::kPhi1, t * v_phi, Vec3::Zero());
  column(K::kKappa0, n, Vec3::Zero());
  column(K::kKappa1, t * n, Vec3::Zero());
  d->F_p(0, K::kDt) = -t * inv_dt * inv_dt;
  d->F_p(0, K::kLineC) = 1.0;
  d->F_p(1, K::kC) = -q / pitch;
  d->F_p(1, K::kP) = c_over_p * q / pitch;
  d->F_p(1, K::kSampleC) = 1.0;
  d->has_ratio = false;
  d->xi = 1.0;
  d->xi_x.setZero();
  d->xi_xx.setZero();
  if (order == Order::kFirst) return true;

  // Second derivatives (the pushbroom's SecondDerivatives with this orbit).
  const double omega_e = p[K::kOmegaE], u_rate = p[K::kURate];
  const Vec3 C_tt = -radius * u_rate * u_rate * r_e -
                    2.0 * radius * u_rate * omega_e * z.cross(t_e) +
                    omega_e * omega_e * z.cross(z.cross(C));
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> O(s.O);
  const Vec3 w_A = V(s.w_A), w_O = V(s.w_O), A_e3 = V(s.A_e3);
  const Vec3 w_A_t = p[K::kOmega1] * p[K::kPhi1] * Vec3(0.0, -s.so, s.co) +
                     p[K::kKappa1] * w_A.cross(A_e3);
  const Vec3 Ow_A = O * w_A;
  const Vec3 w_t = -u_rate * omega_e * z.cross(h_e) + w_O.cross(Ow_A) + O * w_A_t;
  const Vec3 col[3] = {a, b, n};
  Vec3 col_t[3];
  double d_t[3], d_tt[3];
  for (int i = 0; i < 3; ++i) {
    col_t[i] = w.cross(col[i]);
    const Vec3 col_tt = w_t.cross(col[i]) + w.cross(col_t[i]);
    d_t[i] = col_t[i].dot(Delta) - col[i].dot(C_t);
    d_tt[i] = col_tt.dot(Delta) - 2.0 * col_t[i].dot(C_t) - col[i].dot(C_tt);
  }
  const Vec3 tx = t_x.transpose();
  const Eigen::Matrix3d t_xx =
      -(col_t[0] * tx.transpose() + tx * col_t[0].transpose() + d_tt[0] * tx * tx.transpose()) *
      inv_g_t;
  const double d2 = s.d[2];
  const Vec3 q_x = (b - q * n) / d2;
  const double q_t = (d_t[1] - q * d_t[2]) / d2;
  const Eigen::Matrix3d q_xx = -(q_x * n.transpose() + n * q_x.transpose()) / d2;
  const Vec3 q_xt = (col_t[1] - q * col_t[2] - q_x * d_t[2] - n * q_t) / d2;
  const double q_tt = (d_tt[1] - q * d_tt[2] - 2.0 * q_t * d_t[2]) / d2;
  const Eigen::Matrix3d Q_xx = q_xx + q_xt * tx.transpose() + tx * q_xt.transpose() +
                               q_tt * tx * tx.transpose() + q_t * t_xx;
  d->F_xx[0] = t_xx * inv_dt;
  d->F_xx[1] = -c_over_p * Q_xx;
  d->R_F = d->F_xx;
  d->tau_xx = t_xx;
  return true;
}

std::string FormatNumber(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

std::vector<ParamInfo> CircularOrbitPushbroomKernel::Params() {
  const ParamScope img = ParamScope::kImage, cam = ParamScope::kCamera;
  constexpr double kGM = 3.986004418e14;  // m³/s², WGS84
  const double r = 6378137.0 + 830000.0;
  return {
      {"r", "m", r, true, "orbit radius (distance from the earth's centre)", img},
      {"incl", "rad", 98.7 * M_PI / 180.0, true, "orbit inclination", img},
      {"lon_node", "rad", 0.0, true,
       "earth-fixed longitude of the ascending node at t = 0", img},
      {"u0", "rad", 0.0, true, "argument of latitude at t = 0 (angle from the node)", img},
      {"u_rate", "rad/s", std::sqrt(kGM / (r * r * r)), true,
       "angular rate du/dt on the orbit (2 pi / period)", img},
      {"omega_e", "rad/s", kEarthRotationRate, false,
       "earth rotation rate about z (0: inertial object system)", img},
      {"omega0", "rad", 0.0, true, "roll about the along-track axis at t = 0", img},
      {"omega1", "rad/s", 0.0, true, "roll rate", img},
      {"phi0", "rad", 0.0, true, "pitch at t = 0", img},
      {"phi1", "rad/s", 0.0, true, "pitch rate", img},
      {"kappa0", "rad", 0.0, true, "yaw at t = 0", img},
      {"kappa1", "rad/s", 0.0, true, "yaw rate", img},
      {"c", "m", 1.082, false, "focal length (may be freed; never with p)", cam},
      {"p", "m", 1.3e-5, false, "detector pitch", cam},
      {"dt", "s", 1.5e-3, false, "line period (time per line)", cam},
      {"l_c", "px", 2999.5, false, "centre line (t = 0)", cam},
      {"s_c", "px", 2999.5, false, "centre sample (the detector on the optical axis)", cam},
  };
}

template <typename T>
bool CircularOrbitPushbroomKernel::ProjectAtTime(const T* p, const T* x, const T& t, T* out) {
  LineState<T> s;
  ComputeLineState(p, x, t, &s);
  if (s.d[2] == Constant<T>(0.0) || p[kDt] == Constant<T>(0.0) || p[kP] == Constant<T>(0.0)) {
    return false;
  }
  out[0] = p[kLineC] + t / p[kDt];
  out[1] = p[kSampleC] - p[kC] * s.d[1] / (p[kP] * s.d[2]);
  return true;
}

template <typename T>
bool CircularOrbitPushbroomKernel::Project(const T* p, const T* x, T* out) {
  T t;
  if (!ScanTimeInT(p, x, &t)) return false;
  return ProjectAtTime(p, x, t, out);
}

template <typename T>
bool CircularOrbitPushbroomKernel::ProjectionCentre(const T* p, T* eye) {
  LineState<T> s;
  const T origin[3] = {Constant<T>(0.0), Constant<T>(0.0), Constant<T>(0.0)};
  ComputeLineState(p, origin, Constant<T>(0.0), &s);
  for (int k = 0; k < 3; ++k) eye[k] = s.C[k];
  return true;
}

template bool CircularOrbitPushbroomKernel::Project<double>(const double*, const double*,
                                                            double*);
template bool CircularOrbitPushbroomKernel::ProjectAtTime<double>(const double*, const double*,
                                                                  const double&, double*);
#define UNIAT_CIRCULAR_ORBIT_INSTANTIATE(J)                                           \
  template bool CircularOrbitPushbroomKernel::Project<J>(const J*, const J*, J*);     \
  template bool CircularOrbitPushbroomKernel::ProjectAtTime<J>(const J*, const J*,    \
                                                               const J&, J*);
using CircularOrbitJet3 = ceres::Jet<double, 3>;
using CircularOrbitJet20 = ceres::Jet<double, 3 + CircularOrbitPushbroomKernel::kNumParams>;
using CircularOrbitJet2x3 = generated::Jet2<3>;
UNIAT_CIRCULAR_ORBIT_INSTANTIATE(CircularOrbitJet3)
UNIAT_CIRCULAR_ORBIT_INSTANTIATE(CircularOrbitJet20)
UNIAT_CIRCULAR_ORBIT_INSTANTIATE(CircularOrbitJet2x3)
#undef UNIAT_CIRCULAR_ORBIT_INSTANTIATE

// ---------------------------------------------------------------------------
CircularOrbitPushbroomModel::CircularOrbitPushbroomModel() : info_(Kernel::Params()) {}

double CircularOrbitPushbroomModel::MaxScanTime(const double* p) {
  const double by_lines = K::kMaxLinesFromCentre * std::abs(p[K::kDt]);
  const double rate = std::abs(p[K::kURate]);
  return rate > 0.0 ? std::min(by_lines, 0.5 * M_PI / rate) : by_lines;
}

bool CircularOrbitPushbroomModel::Project(const double* p, const Eigen::Vector3d& x,
                                          Eigen::Vector2d* out) const {
  if (!ParamsUsable(p)) return false;
  TrigBase base;
  ComputeTrigBase(p, &base);
  LineState<double> s;
  double t;
  if (Solve(p, base, x.data(), &t, s) != ScanTimeStatus::kOk || s.d[2] == 0.0) return false;
  (*out)[0] = p[K::kLineC] + t / p[K::kDt];
  (*out)[1] = p[K::kSampleC] - p[K::kC] * s.d[1] / (p[K::kP] * s.d[2]);  // as ProjectAtTime
  return true;
}

bool CircularOrbitPushbroomModel::Evaluate(const double* params, const Eigen::Vector3d& x,
                                           Order order, TakingDerivatives* d) const {
  if (!ParamsUsable(params)) return false;
  TrigBase base;
  ComputeTrigBase(params, &base);
  LineState<double> s;
  double t;
  if (Solve(params, base, x.data(), &t, s) != ScanTimeStatus::kOk) return false;
  return EvaluateAtTime(params, s, t, order, d);
}

bool CircularOrbitPushbroomModel::EvaluateAtScanTime(const double* params,
                                                     const Eigen::Vector3d& x, double t,
                                                     Order order, TakingDerivatives* d) {
  if (!ParamsUsable(params) || !std::isfinite(t)) return false;
  TrigBase base;
  ComputeTrigBase(params, &base);
  LineState<double> s;
  ComputeLineState(params, base, x.data(), t, &s);
  return EvaluateAtTime(params, s, t, order, d);
}

bool CircularOrbitPushbroomModel::EvaluateAtTau(const double* params, const Eigen::Vector3d& x,
                                                double tau, Order order,
                                                TakingDerivatives* d) const {
  if (order == Order::kSecond) return false;
  return EvaluateAtScanTime(params, x, tau, order, d);
}

bool CircularOrbitPushbroomModel::EvaluateAutodiff(const double* params,
                                                   const Eigen::Vector3d& x, Order order,
                                                   TakingDerivatives* d) const {
  if (!ParamsUsable(params)) return false;
  if (!GeneratedTakingModel<Kernel>::EvaluateGenerated(params, x, order, d)) return false;
  if (order == Order::kSecond) d->R_F = d->F_xx;
  return true;
}

bool CircularOrbitPushbroomModel::ProjectionCentre(const double* params, Eigen::Vector3d* eye,
                                                   ParamJacobian<3>* eye_p) const {
  using J = ceres::Jet<double, K::kNumParams>;
  J pj[K::kNumParams], ej[3];
  for (int q = 0; q < K::kNumParams; ++q) pj[q] = J(params[q], q);
  Kernel::ProjectionCentre(pj, ej);
  if (eye_p != nullptr) eye_p->resize(3, K::kNumParams);
  for (int m = 0; m < 3; ++m) {
    (*eye)[m] = ej[m].a;
    if (eye_p != nullptr) {
      for (int q = 0; q < K::kNumParams; ++q) (*eye_p)(m, q) = ej[m].v[q];
    }
  }
  return eye->allFinite();
}

bool CircularOrbitPushbroomModel::SetProjectionCentre(double* p, const Eigen::Vector3d& eye) const {
  const double r = eye.norm();
  const double si = std::sin(p[K::kIncl]), ci = std::cos(p[K::kIncl]);
  if (!(r > 0.0) || !std::isfinite(r)) return false;
  // r̂_z = sin u · sin i.
  const double z = eye[2] / r;
  if (std::abs(z) > std::abs(si) * (1.0 + 1e-15) || si == 0.0) return false;
  double u = std::asin(std::clamp(z / si, -1.0, 1.0));
  if (std::cos(p[K::kU0]) < 0.0) u = M_PI - u;  // keep ascending / descending
  // The horizontal part of r̂ is (cos u, sin u·cos i) turned by Ω.
  const double lon = std::atan2(eye[1], eye[0]) - std::atan2(std::sin(u) * ci, std::cos(u));
  p[K::kRadius] = r;
  p[K::kU0] = u;
  p[K::kLonNode] = std::remainder(lon, 2.0 * M_PI);
  Eigen::Vector3d now;
  if (!ProjectionCentre(p, &now, nullptr)) return false;
  return (now - eye).norm() <= 1e-9 * r;
}

bool CircularOrbitPushbroomModel::InFront(const double* params, const Eigen::Vector3d& x) const {
  double t;
  return SolveScanTime(params, x, &t) == ScanTimeStatus::kOk;
}

bool CircularOrbitPushbroomModel::CheckParams(const double* p, std::string* error) const {
  if (!CheckLineSensorParams(K::kName, info_, p, K::kC, K::kP, K::kDt, error)) return false;
  if (!(p[K::kRadius] > 0.0)) {
    *error = "orbit radius r must be > 0 m, got " + FormatNumber(p[K::kRadius]);
    return false;
  }
  return true;
}

bool CircularOrbitPushbroomModel::OrientationAt(const double* p, double t, Eigen::Vector3d* C,
                                                Eigen::Matrix3d* R) {
  LineState<double> s;
  const double origin[3] = {0.0, 0.0, 0.0};
  ComputeLineState(p, origin, t, &s);
  for (int i = 0; i < 3; ++i) {
    (*C)[i] = s.C[i];
    for (int j = 0; j < 3; ++j) (*R)(i, j) = s.R[3 * i + j];
  }
  return C->allFinite() && R->allFinite();
}

ScanTimeStatus CircularOrbitPushbroomModel::SolveScanTime(const double* p,
                                                          const Eigen::Vector3d& x,
                                                          double* t_star) {
  if (!ParamsUsable(p)) return ScanTimeStatus::kBadParams;
  return Solve(p, x.data(), t_star);
}

std::string CircularOrbitPushbroomModel::WhyNotProjected(const double* p,
                                                         const Eigen::Vector3d& x) {
  double t;
  switch (SolveScanTime(p, x, &t)) {
    case ScanTimeStatus::kOk:
      break;
    case ScanTimeStatus::kBadParams:
      return "invalid circular-orbit-pushbroom parameters (need r > 0, c > 0, p > 0, dt != 0, "
             "all finite)";
    case ScanTimeStatus::kNoRoot:
      return "no image line within " + FormatNumber(MaxScanTime(p)) +
             " s of the centre line's time (1e6 lines or a quarter revolution) sees the point";
    case ScanTimeStatus::kBehind: {
      LineState<double> s;
      ComputeLineState(p, x.data(), t, &s);
      if (s.d[2] < 0.0) {
        return "the earth hides the point from the line that sees it (at t = " +
               FormatNumber(t) + " s)";
      }
      return "the point lies behind the sensor (the line that contains it looks away)";
    }
  }
  double out[2];
  if (!Kernel::ProjectAtTime(p, x.data(), t, out)) {
    return "the point lies in the sensor's focal plane at its scan time";
  }
  return "";
}

bool CircularOrbitPushbroomModel::ImageToGround(const double* p, double line, double sample,
                                                double radius, Eigen::Vector3d* x) {
  if (!ParamsUsable(p)) return false;
  const double t = (line - p[K::kLineC]) * p[K::kDt];
  Eigen::Vector3d C;
  Eigen::Matrix3d R;
  if (!OrientationAt(p, t, &C, &R)) return false;
  const Eigen::Vector3d v =
      R * Eigen::Vector3d(0.0, (sample - p[K::kSampleC]) * p[K::kP], -p[K::kC]);
  // |C + λv|² = radius²: λ² v·v + 2λ C·v + C·C − radius² = 0, nearest λ > 0.
  const double a = v.squaredNorm(), b = C.dot(v), c = C.squaredNorm() - radius * radius;
  const double disc = b * b - a * c;
  if (!(disc >= 0.0) || a == 0.0) return false;
  const double root = std::sqrt(disc);
  double lambda = (-b - root) / a;
  if (!(lambda > 0.0)) lambda = (-b + root) / a;
  if (!(lambda > 0.0)) return false;
  *x = C + lambda * v;
  return true;
}

std::unique_ptr<TakingModel> MakeCircularOrbitPushbroomModel() {
  return std::make_unique<CircularOrbitPushbroomModel>();
}

}  // namespace uniat::models
