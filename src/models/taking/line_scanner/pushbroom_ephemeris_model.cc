#include "models/taking/line_scanner/pushbroom_ephemeris_model.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include <GeographicLib/Geocentric.hpp>
#include <ceres/jet.h>

#include "models/generated_model.h"
#include "models/rotation.h"
#include "models/scalar.h"

namespace uniat::models {
namespace {

using EphModel = PushbroomEphemerisModel;

inline double ScalarPart(double v) { return v; }
template <typename U, int N>
double ScalarPart(const ceres::Jet<U, N>& j) {
  return ScalarPart(j.a);
}

// A double or a T as a T (nested Jets do not mix with double).
template <typename T, typename U>
T AsT(const U& v) {
  if constexpr (std::is_same_v<U, double> && !std::is_same_v<T, double>) {
    return Constant<T>(v);
  } else {
    return v;
  }
}

// Row-major 3 × 3 helpers for any scalar type.
template <typename T, typename U>
void MatMul(const T* A, const U* B, T* C) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      C[3 * i + j] = A[3 * i] * AsT<T>(B[j]) + A[3 * i + 1] * AsT<T>(B[3 + j]) +
                      A[3 * i + 2] * AsT<T>(B[6 + j]);
    }
  }
}
template <typename T, typename U>
void MatVec(const T* A, const U* v, T* out) {
  for (int i = 0; i < 3; ++i) {
    out[i] = A[3 * i] * AsT<T>(v[0]) + A[3 * i + 1] * AsT<T>(v[1]) + A[3 * i + 2] * AsT<T>(v[2]);
  }
}
template <typename T, typename U>
void MatTVec(const T* A, const U* v, T* out) {
  for (int i = 0; i < 3; ++i) {
    out[i] = A[i] * AsT<T>(v[0]) + A[3 + i] * AsT<T>(v[1]) + A[6 + i] * AsT<T>(v[2]);
  }
}

// Everything of one evaluation at scan time τ (see the header's formulas).
template <typename T>
struct State {
  T P[3], V[3];  // sensor position (m) and velocity (m/s), ECEF
  T Rb[9];       // body → ECEF
  T phi[3];      // correction angles (rad)
  T Rc[9];       // R_c = R_x R_y R_z(φ)
  T M[9];        // camera → ECEF
  T C[3];        // perspective centre (m)
  T r[3];        // x − C
  T a[3];        // apparent direction
  T b[3];        // R_bᵀ a (body frame)
  T d[3];        // Mᵀ a (camera frame)
  T xi[2];       // focal-plane point (mm)
  T g;           // across-line offset n·(ξ − O)/p (px)
  T g_scaled;    // n·(f (d1, d2) − O d3)/p: same roots, defined for d3 <= 0
  T line, sample;
};

}  // namespace

// The templated kernel (friend of the model: reads its data).
struct EphemerisKernel {
  template <typename T>
  static void Position(const EphModel& m, const T& tau, T* P, T* V) {
    const SampledEphemeris& e = m.data_;
    const double h = e.position_interval_s;
    const int n = static_cast<int>(e.positions_m.size());
    int i = static_cast<int>(std::floor((ScalarPart(tau) - e.position_start_s) / h));
    i = std::clamp(i, 0, n - 2);
    const T u = (tau - Constant<T>(e.position_start_s + i * h)) / Constant<T>(h);
    const T u2 = u * u, u3 = u2 * u;
    const T h00 = Constant<T>(2.0) * u3 - Constant<T>(3.0) * u2 + Constant<T>(1.0);
    const T h10 = u3 - Constant<T>(2.0) * u2 + u;
    const T h01 = Constant<T>(3.0) * u2 - Constant<T>(2.0) * u3;
    const T h11 = u3 - u2;
    const T d00 = Constant<T>(6.0) * u2 - Constant<T>(6.0) * u;
    const T d10 = Constant<T>(3.0) * u2 - Constant<T>(4.0) * u + Constant<T>(1.0);
    const T d01 = -d00;
    const T d11 = Constant<T>(3.0) * u2 - Constant<T>(2.0) * u;
    const Eigen::Vector3d& P0 = e.positions_m[i];
    const Eigen::Vector3d& P1 = e.positions_m[i + 1];
    const Eigen::Vector3d& V0 = e.velocities_m_s[i];
    const Eigen::Vector3d& V1 = e.velocities_m_s[i + 1];
    for (int k = 0; k < 3; ++k) {
      P[k] = h00 * Constant<T>(P0[k]) + h10 * Constant<T>(h * V0[k]) + h01 * Constant<T>(P1[k]) +
             h11 * Constant<T>(h * V1[k]);
      V[k] = (d00 * Constant<T>(P0[k]) + d01 * Constant<T>(P1[k])) / Constant<T>(h) +
             d10 * Constant<T>(V0[k]) + d11 * Constant<T>(V1[k]);
    }
  }

  template <typename T>
  static void Attitude(const EphModel& m, const T& tau, T* Rb) {
    const SampledEphemeris& e = m.data_;
    const double h = e.attitude_interval_s;
    const int n = static_cast<int>(m.q_.size());
    int i = static_cast<int>(std::floor((ScalarPart(tau) - e.attitude_start_s) / h));
    i = std::clamp(i, 1, n - 3);
    const T u = (tau - Constant<T>(e.attitude_start_s + i * h)) / Constant<T>(h);
    // Catmull-Rom on the nodes −1, 0, 1, 2 (cubic Hermite between nodes 0
    // and 1 with central-difference tangents: C¹ across nodes).
    const T u2 = u * u, u3 = u2 * u;
    const T L[4] = {Constant<T>(0.5) * (-u + Constant<T>(2.0) * u2 - u3),
                    Constant<T>(0.5) * (Constant<T>(2.0) - Constant<T>(5.0) * u2 + Constant<T>(3.0) * u3),
                    Constant<T>(0.5) * (u + Constant<T>(4.0) * u2 - Constant<T>(3.0) * u3),
                    Constant<T>(0.5) * (u3 - u2)};
    T q[4];
    for (int k = 0; k < 4; ++k) {
      q[k] = L[0] * Constant<T>(m.q_[i - 1][k]) + L[1] * Constant<T>(m.q_[i][k]) +
             L[2] * Constant<T>(m.q_[i + 1][k]) + L[3] * Constant<T>(m.q_[i + 2][k]);
    }
    RotationFromQuaternion(q, Rb);
  }

  template <typename T>
  static T LineOfTime(const EphModel& m, const T& tau) {
    const auto& k = m.data_.line_times;
    const double t = ScalarPart(tau);
    size_t j = 0;
    while (j + 2 < k.size() && t > k[j + 1][1]) ++j;
    const double rate = (k[j + 1][0] - k[j][0]) / (k[j + 1][1] - k[j][1]);
    return Constant<T>(k[j][0]) + (tau - Constant<T>(k[j][1])) * Constant<T>(rate);
  }

  // The apparent ground point x_a of x seen from C (refraction, header).
  template <typename T>
  static void Refract(const EphModel& m, const T* x, const T* C, T* xa) {
    using std::exp;
    using std::sqrt;
    const SampledEphemeris& e = m.data_;
    if (!e.atmospheric_refraction) {
      for (int k = 0; k < 3; ++k) xa[k] = x[k];
      return;
    }
    constexpr double a = 6378137.0, b = a * (1.0 - 1.0 / 298.257223563);
    // Ellipsoid normal and height (|x| less the ellipsoid's radius in x's
    // direction: within metres of h, which moves Δ by < 1e-3).
    T u[3] = {x[0] / Constant<T>(a * a), x[1] / Constant<T>(a * a), x[2] / Constant<T>(b * b)};
    const T un = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (int k = 0; k < 3; ++k) u[k] = u[k] / un;
    const T rho2 = x[0] * x[0] + x[1] * x[1], z2 = x[2] * x[2];
    const T R2 = rho2 + z2;
    const T R_ell = Constant<T>(a * b) / sqrt((Constant<T>(b * b) * rho2 + Constant<T>(a * a) * z2) / R2);
    const T h = sqrt(R2) - R_ell;
    T r[3];
    for (int k = 0; k < 3; ++k) r[k] = x[k] - C[k];
    const T ru = r[0] * u[0] + r[1] * u[1] + r[2] * u[2];  // < 0: C above x
    if (!(ScalarPart(ru) < 0.0)) {
      for (int k = 0; k < 3; ++k) xa[k] = x[k];
      return;
    }
    const T r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    const T K = Constant<T>(e.refraction_integral_m) * exp(-h / Constant<T>(e.pressure_scale_height_m));
    // Δ·ê = K tan z sec² z ê = K |r|² e / |r·u|³, e = r − (r·u) u.
    const T factor = K * r2 / (-ru * ru * ru);
    for (int k = 0; k < 3; ++k) xa[k] = x[k] + factor * (r[k] - ru * u[k]);
  }

  // Fills *s at scan time τ; false where d3 <= 0 (then only g_scaled is set).
  // Rc_fixed: R_c precomputed (row-major) where the parameters are constants
  // and the rates zero (FixedRc), else nullptr: R_c from φ(τ) here.
  template <typename T>
  static bool Compute(const EphModel& m, const T* p, const T* x, const T& tau, State<T>* s,
                      const double* Rc_fixed = nullptr) {
    using std::sqrt;
    const EphModel::Camera& cam = m.camera_;
    Position(m, tau, s->P, s->V);
    Attitude(m, tau, s->Rb);
    const T dtau = tau - Constant<T>(m.tau_ref_);
    for (int k = 0; k < 3; ++k) s->phi[k] = p[EphModel::kRoll + k] + p[EphModel::kRollRate + k] * dtau;
    // R_x(φ1) R_y(φ2) R_z(φ3) is rotation.h's R_ω R_φ R_κ.
    if (Rc_fixed != nullptr) {
      for (int k = 0; k < 9; ++k) s->Rc[k] = Constant<T>(Rc_fixed[k]);
    } else {
      RotationFromOmegaPhiKappa(s->phi[0], s->phi[1], s->phi[2], s->Rc);
    }
    T RbRc[9];
    MatMul(s->Rb, s->Rc, RbRc);
    MatMul(RbRc, cam.R_cb, s->M);
    T offset[3];
    MatVec(s->Rb, cam.c_b, offset);
    for (int k = 0; k < 3; ++k) s->C[k] = s->P[k] + offset[k] + p[EphModel::kDX + k];
    T xa[3];
    Refract(m, x, s->C, xa);
    for (int k = 0; k < 3; ++k) s->r[k] = xa[k] - s->C[k];
    if (m.data_.velocity_aberration) {
      const T range = sqrt(s->r[0] * s->r[0] + s->r[1] * s->r[1] + s->r[2] * s->r[2]);
      const T k_light = range / Constant<T>(EphModel::kLightSpeed);
      const T w = Constant<T>(EphModel::kEarthRotation);
      // ω_E × r with ω_E = (0, 0, w).
      const T wxr[3] = {-w * s->r[1], w * s->r[0], Constant<T>(0.0)};
      for (int k = 0; k < 3; ++k) s->a[k] = s->r[k] + k_light * (s->V[k] - wxr[k]);
    } else {
      for (int k = 0; k < 3; ++k) s->a[k] = s->r[k];
    }
    MatTVec(s->Rb, s->a, s->b);
    MatTVec(s->M, s->a, s->d);
    const T f = Constant<T>(cam.f_mm);
    const T inv_p = Constant<T>(1.0 / cam.pitch_mm);
    s->g_scaled = (Constant<T>(cam.cos_theta) * (f * s->d[0] - Constant<T>(cam.ox_mm) * s->d[2]) +
                   Constant<T>(cam.sin_theta) * (f * s->d[1] - Constant<T>(cam.oy_mm) * s->d[2])) *
                  inv_p;
    if (!(ScalarPart(s->d[2]) > 0.0)) return false;
    s->xi[0] = f * s->d[0] / s->d[2];
    s->xi[1] = f * s->d[1] / s->d[2];
    const T ex = s->xi[0] - Constant<T>(cam.ox_mm), ey = s->xi[1] - Constant<T>(cam.oy_mm);
    s->g = (Constant<T>(cam.cos_theta) * ex + Constant<T>(cam.sin_theta) * ey) * inv_p;
    s->sample = (Constant<T>(cam.sin_theta) * ex - Constant<T>(cam.cos_theta) * ey) * inv_p;
    s->line = LineOfTime(m, tau);
    return true;
  }

  // R_c of constant parameters without drift (the trigonometry once per
  // point instead of once per Newton step); false (Rc unset) with drift.
  static bool FixedRc(const double* p, double* Rc) {
    if (p[EphModel::kRollRate] != 0.0 || p[EphModel::kPitchRate] != 0.0 ||
        p[EphModel::kYawRate] != 0.0) {
      return false;
    }
    RotationFromOmegaPhiKappa(p[EphModel::kRoll], p[EphModel::kPitch], p[EphModel::kYaw], Rc);
    return true;
  }

  // g and ∂g/∂τ at fixed x and parameters (double).
  static bool Slope(const EphModel& m, const double* p, const double* x, double tau, double* g,
                    double* g_t, bool scaled = false, const double* Rc_fixed = nullptr) {
    using J = ceres::Jet<double, 1>;
    J pj[EphModel::kNumParams], xj[3];
    for (int q = 0; q < EphModel::kNumParams; ++q) pj[q] = J(p[q]);
    for (int k = 0; k < 3; ++k) xj[k] = J(x[k]);
    State<J> s;
    const bool front = Compute(m, pj, xj, J(tau, 0), &s, Rc_fixed);
    if (!front && !scaled) return false;
    const J& v = scaled ? s.g_scaled : s.g;
    *g = v.a;
    *g_t = v.v[0];
    return std::isfinite(*g) && std::isfinite(*g_t);
  }

  static ScanTimeStatus Solve(const EphModel& m, const double* p, const double* x, double* tau_out) {
    const double lo_t = m.tau_min_, hi_t = m.tau_max_;
    double Rc_storage[9];
    const double* Rc = FixedRc(p, Rc_storage) ? Rc_storage : nullptr;
    double tau = m.tau_ref_;
    if (m.has_predictor_) {
      const Eigen::Vector3d dx = Eigen::Map<const Eigen::Vector3d>(x) - m.predictor_x0_;
      tau = std::clamp(m.predictor_tau0_ + m.predictor_tau_x_.dot(dx), lo_t, hi_t);
      if (!std::isfinite(tau)) tau = m.tau_ref_;
    }
    for (int iter = 0; iter < 30; ++iter) {
      double g, g_t;
      if (!Slope(m, p, x, tau, &g, &g_t, false, Rc) || g_t == 0.0) break;
      const double step = g / g_t;
      const double next = tau - step;
      if (!(next >= lo_t && next <= hi_t)) break;
      tau = next;
      // Quadratic convergence: after a step of 1e-7 s the error is
      // ~|g_ττ/2g_τ|·1e-14 s (< 1e-12 s for attitude changing on time
      // scales above 0.01 s; lines last 4e-5 s).
      if (std::abs(step) <= 1e-7) {
        *tau_out = tau;
        return ScanTimeStatus::kOk;
      }
    }
    // Bracketing on the scaled offset (defined behind the sensor as well).
    constexpr int kSteps = 64;
    double prev_t = lo_t, prev_g, dummy;
    if (!Slope(m, p, x, prev_t, &prev_g, &dummy, true)) return ScanTimeStatus::kNoRoot;
    for (int k = 1; k <= kSteps; ++k) {
      const double t = lo_t + (hi_t - lo_t) * k / kSteps;
      double gk;
      if (!Slope(m, p, x, t, &gk, &dummy, true)) return ScanTimeStatus::kNoRoot;
      if ((gk < 0.0) != (prev_g < 0.0) || gk == 0.0) {
        double a = prev_t, b = t, ga = prev_g;
        for (int it = 0; it < 200 && b - a > 1e-13; ++it) {
          const double mid = 0.5 * (a + b);
          double gm;
          Slope(m, p, x, mid, &gm, &dummy, true);
          if ((gm < 0.0) == (ga < 0.0)) {
            a = mid;
            ga = gm;
          } else {
            b = mid;
          }
        }
        const double root = 0.5 * (a + b);
        State<double> s;
        const double* pp = p;
        if (!Compute(m, pp, x, root, &s)) return ScanTimeStatus::kBehind;
        // Polish with Newton (rounding level).
        double t_star = root;
        for (int it = 0; it < 3; ++it) {
          double g, g_t;
          if (!Slope(m, p, x, t_star, &g, &g_t) || g_t == 0.0) break;
          t_star -= g / g_t;
        }
        *tau_out = t_star;
        return ScanTimeStatus::kOk;
      }
      prev_t = t;
      prev_g = gk;
    }
    return ScanTimeStatus::kNoRoot;
  }

  // Value and derivatives through Jets: kFirst with one chord step, kSecond
  // (Hessian w.r.t. x) with two.
  static bool Generated(const EphModel& m, const double* p, const Eigen::Vector3d& x, Order order,
                        TakingDerivatives* d) {
    double tau;
    if (Solve(m, p, x.data(), &tau) != ScanTimeStatus::kOk) return false;
    double g0, slope;
    if (!Slope(m, p, x.data(), tau, &g0, &slope) || slope == 0.0) return false;
    constexpr int kN = 3 + EphModel::kNumParams;
    using J = ceres::Jet<double, kN>;
    J pj[EphModel::kNumParams], xj[3];
    for (int k = 0; k < 3; ++k) xj[k] = J(x[k], k);
    for (int q = 0; q < EphModel::kNumParams; ++q) pj[q] = J(p[q], 3 + q);
    State<J> s;
    if (!Compute(m, pj, xj, J(tau), &s)) return false;
    const J tau1 = J(tau) - s.g / slope;
    if (!Compute(m, pj, xj, tau1, &s)) return false;
    d->xp = Eigen::Vector2d(s.line.a, s.sample.a);
    d->has_ratio = false;
    d->xi = 1.0;
    d->xi_x.setZero();
    d->xi_xx.setZero();
    if (order == Order::kValue) return true;
    d->F_p.resize(2, EphModel::kNumParams);
    for (int k = 0; k < 3; ++k) {
      d->F_x(0, k) = s.line.v[k];
      d->F_x(1, k) = s.sample.v[k];
    }
    for (int q = 0; q < EphModel::kNumParams; ++q) {
      d->F_p(0, q) = s.line.v[3 + q];
      d->F_p(1, q) = s.sample.v[3 + q];
    }
    if (order == Order::kFirst) return true;
    return Hessian(m, p, x, tau, slope, d);
  }

  static bool Hessian(const EphModel& m, const double* p, const Eigen::Vector3d& x, double tau,
                      double slope, TakingDerivatives* d) {
    using J2 = generated::Jet2<3>;
    J2 p2[EphModel::kNumParams], x2[3];
    for (int q = 0; q < EphModel::kNumParams; ++q) p2[q] = generated::ConstantJet2<3>(p[q]);
    for (int k = 0; k < 3; ++k) x2[k] = generated::SeedJet2<3>(x[k], k);
    State<J2> s;
    J2 t = generated::ConstantJet2<3>(tau);
    for (int step = 0; step < 2; ++step) {
      if (!Compute(m, p2, x2, t, &s)) return false;
      t = t - s.g / generated::ConstantJet2<3>(slope);
    }
    if (!Compute(m, p2, x2, t, &s)) return false;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        d->F_xx[0](i, j) = s.line.v[i].v[j];
        d->F_xx[1](i, j) = s.sample.v[i].v[j];
      }
    }
    d->R_F = d->F_xx;
    return true;
  }

  // Analytic first derivatives at the converged τ* (header).
  // At the solved τ*, or at a given τ (`tau_given`, kValue/kFirst only:
  // the implicit-time terms as if it were the root).
  static bool Analytic(const EphModel& m, const double* p, const Eigen::Vector3d& x, Order order,
                       TakingDerivatives* d, const double* tau_given = nullptr) {
    double tau;
    if (tau_given != nullptr) {
      if (order == Order::kSecond || !std::isfinite(*tau_given)) return false;
      tau = *tau_given;
    } else if (Solve(m, p, x.data(), &tau) != ScanTimeStatus::kOk) {
      return false;
    }
    using J = ceres::Jet<double, 1>;
    J pj[EphModel::kNumParams], xj[3];
    for (int q = 0; q < EphModel::kNumParams; ++q) pj[q] = J(p[q]);
    for (int k = 0; k < 3; ++k) xj[k] = J(x[k]);
    State<J> s;
    double Rc_storage[9];
    const double* Rc_fixed = FixedRc(p, Rc_storage) ? Rc_storage : nullptr;
    if (!Compute(m, pj, xj, J(tau, 0), &s, Rc_fixed)) return false;
    d->xp = Eigen::Vector2d(s.line.a, s.sample.a);
    d->has_ratio = false;
    d->xi = 1.0;
    d->xi_x.setZero();
    d->xi_xx.setZero();
    if (order == Order::kValue) return true;
    const double g_t = s.g.v[0], line_t = s.line.v[0], sample_t = s.sample.v[0];
    if (g_t == 0.0) return false;
    const EphModel::Camera& cam = m.camera_;
    Eigen::Matrix3d M, Rc, Rcb;
    Eigen::Vector3d r, V, b, dv;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        M(i, j) = s.M[3 * i + j].a;
        Rc(i, j) = s.Rc[3 * i + j].a;
        Rcb(i, j) = cam.R_cb[3 * i + j];
      }
      r[i] = s.r[i].a;
      V[i] = s.V[i].a;
      b[i] = s.b[i].a;
      dv[i] = s.d[i].a;
    }
    // ∂a/∂x = I + (1/c)[(V − ω×r) r̂ᵀ − |r| [ω]×].
    Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
    if (m.data_.velocity_aberration) {
      const double range = r.norm();
      const Eigen::Vector3d w(0.0, 0.0, EphModel::kEarthRotation);
      Eigen::Matrix3d wx;
      wx << 0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0;
      A += ((V - w.cross(r)) * (r / range).transpose() - range * wx) / EphModel::kLightSpeed;
    }
    // Refraction: ∂x_a/∂x = I + D_x, ∂x_a/∂C = D_C (a 6-variable Jet).
    Eigen::Matrix3d r_x = Eigen::Matrix3d::Identity(), r_C = -Eigen::Matrix3d::Identity();
    if (m.data_.atmospheric_refraction) {
      using J6 = ceres::Jet<double, 6>;
      J6 x6[3], C6[3], xa6[3];
      for (int k = 0; k < 3; ++k) {
        x6[k] = J6(x[k], k);
        C6[k] = J6(s.C[k].a, 3 + k);
      }
      Refract(m, x6, C6, xa6);
      for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) {
          r_x(i, k) = xa6[i].v[k];
          r_C(i, k) += xa6[i].v[3 + k];
        }
      }
    }
    const Eigen::Matrix3d d_x = M.transpose() * A * r_x;
    const Eigen::Matrix3d d_P = M.transpose() * A * r_C;
    // ∂(ξ)/∂d, then the offset and the sample along d.
    const double f = cam.f_mm, d3 = dv[2];
    Eigen::Matrix<double, 2, 3> xi_d;
    xi_d << f / d3, 0.0, -f * dv[0] / (d3 * d3), 0.0, f / d3, -f * dv[1] / (d3 * d3);
    const Eigen::RowVector3d g_d =
        (cam.cos_theta * xi_d.row(0) + cam.sin_theta * xi_d.row(1)) / cam.pitch_mm;
    const Eigen::RowVector3d s_d =
        (cam.sin_theta * xi_d.row(0) - cam.cos_theta * xi_d.row(1)) / cam.pitch_mm;
    const Eigen::RowVector3d g_x = g_d * d_x, s_x = s_d * d_x;
    const Eigen::RowVector3d t_x = -g_x / g_t;
    d->F_x.row(0) = line_t * t_x;
    d->F_x.row(1) = s_x + sample_t * t_x;
    // The implicit variable τ for segment tables (model.h), ECEF here.
    d->has_tau = true;
    d->tau = tau;
    d->tau_x = t_x;
    d->F_p.resize(2, EphModel::kNumParams);
    // ΔP moves C.
    {
      const Eigen::RowVector3d g_P = g_d * d_P, s_P = s_d * d_P;
      const Eigen::RowVector3d t_P = -g_P / g_t;
      for (int k = 0; k < 3; ++k) {
        d->F_p(0, EphModel::kDX + k) = line_t * t_P[k];
        d->F_p(1, EphModel::kDX + k) = s_P[k] + sample_t * t_P[k];
      }
    }
    // Angles: ∂d/∂φ_k = R_cbᵀ R_cᵀ (b × u_k), u1 = e1, u2 = R_x(φ1) e2, u3 = R_c e3.
    const double phi1 = s.phi[0].a;
    const Eigen::Vector3d u[3] = {Eigen::Vector3d::UnitX(),
                                  Eigen::Vector3d(0.0, std::cos(phi1), std::sin(phi1)),
                                  Rc.col(2)};
    const double dtau = tau - m.tau_ref_;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d d_phi = Rcb.transpose() * (Rc.transpose() * b.cross(u[k]));
      const double g_phi = g_d.dot(d_phi), s_phi = s_d.dot(d_phi);
      const double t_phi = -g_phi / g_t;
      const double line_phi = line_t * t_phi, sample_phi = s_phi + sample_t * t_phi;
      d->F_p(0, EphModel::kRoll + k) = line_phi;
      d->F_p(1, EphModel::kRoll + k) = sample_phi;
      d->F_p(0, EphModel::kRollRate + k) = line_phi * dtau;
      d->F_p(1, EphModel::kRollRate + k) = sample_phi * dtau;
    }
    if (order == Order::kFirst) return true;
    double g0, slope;
    if (!Slope(m, p, x.data(), tau, &g0, &slope) || slope == 0.0) return false;
    if (!Hessian(m, p, x, tau, slope, d)) return false;
    // ℓ(τ) is linear between the TLC knots: τ_xx = ℓ_xx/ℓ_τ there.
    d->tau_xx = d->F_xx[0] / line_t;
    return true;
  }

  // (ℓ, s) at τ in the arithmetic of Analytic (a one-variable Jet: its
  // division rounds as a·(1/b)), so that Project and Evaluate agree to the bit.
  static bool LineSample(const EphModel& m, const double* p, const double* x, double tau,
                         Eigen::Vector2d* out) {
    using J = ceres::Jet<double, 1>;
    J pj[EphModel::kNumParams], xj[3];
    for (int q = 0; q < EphModel::kNumParams; ++q) pj[q] = J(p[q]);
    for (int k = 0; k < 3; ++k) xj[k] = J(x[k]);
    double Rc_storage[9];
    State<J> s;
    if (!Compute(m, pj, xj, J(tau, 0), &s, FixedRc(p, Rc_storage) ? Rc_storage : nullptr)) {
      return false;
    }
    *out = Eigen::Vector2d(s.line.a, s.sample.a);
    return true;
  }
};

// ---------------------------------------------------------------------------
std::unique_ptr<PushbroomEphemerisModel> PushbroomEphemerisModel::Create(
    const SampledEphemeris& e, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error != nullptr) *error = "pushbroom-ephemeris: " + why;
    return nullptr;
  };
  if (e.positions_m.size() < 2) return fail("needs at least 2 ephemeris samples");
  if (e.velocities_m_s.size() != e.positions_m.size()) {
    return fail("ephemeris positions and velocities differ in number");
  }
  if (e.body_to_ecef.size() < 4) return fail("needs at least 4 attitude samples");
  if (!(e.position_interval_s > 0.0) || !(e.attitude_interval_s > 0.0)) {
    return fail("sample intervals must be > 0");
  }
  if (e.line_times.size() < 2) return fail("needs at least 2 (line, time) knots");
  for (size_t k = 1; k < e.line_times.size(); ++k) {
    if (!(e.line_times[k][0] > e.line_times[k - 1][0]) ||
        !(e.line_times[k][1] > e.line_times[k - 1][1])) {
      return fail("(line, time) knots must increase in both");
    }
  }
  if (!(e.principal_distance_mm > 0.0)) return fail("principal distance must be > 0");
  if (!(e.detector_pitch_mm > 0.0)) return fail("detector pitch must be > 0");
  if (e.num_rows <= 0 || e.num_columns <= 0) return fail("image size must be > 0");
  for (const auto& q : e.body_to_ecef) {
    if (!(q.norm() > 0.5 && q.norm() < 2.0)) return fail("attitude quaternion far from unit");
  }
  const double pos_end = e.position_start_s + (e.positions_m.size() - 1) * e.position_interval_s;
  const double att_end =
      e.attitude_start_s + (e.body_to_ecef.size() - 1) * e.attitude_interval_s;
  const double lo = std::max(e.position_start_s, e.attitude_start_s);
  const double hi = std::min(pos_end, att_end);
  if (!(hi > lo)) return fail("ephemeris and attitude spans do not overlap");
  std::unique_ptr<PushbroomEphemerisModel> m(new PushbroomEphemerisModel(e));
  m->tau_min_ = lo;
  m->tau_max_ = hi;
  m->tau_ref_ = m->TimeOfLine(0.5 * (e.num_rows - 1));
  if (m->tau_ref_ < lo || m->tau_ref_ > hi) {
    return fail("the image's centre line lies outside the ephemeris/attitude span");
  }
  // The start predictor, from the image centre on the ellipsoid.
  const std::vector<double> zero(kNumParams, 0.0);
  Eigen::Vector3d x0;
  TakingDerivatives d;
  // (No object frame yet: x0 and the predictor are ECEF, as Solve's input.)
  if (m->ImageToGround(zero.data(), 0.5 * (e.num_rows - 1), 0.5 * (e.num_columns - 1), 0.0, &x0) &&
      m->Evaluate(zero.data(), x0, Order::kFirst, &d)) {
    double tau0;
    if (m->SolveScanTime(zero.data(), x0, &tau0) == ScanTimeStatus::kOk) {
      const double period = m->TimeOfLine(1.0) - m->TimeOfLine(0.0);
      m->predictor_x0_ = x0;
      m->predictor_tau0_ = tau0;
      m->predictor_tau_x_ = d.F_x.row(0) * period;  // ∂τ*/∂x = ∂ℓ/∂x · dτ/dℓ
      m->has_predictor_ = true;
    }
  }
  return m;
}

PushbroomEphemerisModel::PushbroomEphemerisModel(const SampledEphemeris& e) : data_(e) {
  q_.reserve(e.body_to_ecef.size());
  for (const Eigen::Quaterniond& q : e.body_to_ecef) {
    Eigen::Vector4d v(q.w(), q.x(), q.y(), q.z());
    if (!q_.empty() && v.dot(q_.back()) < 0.0) v = -v;
    q_.push_back(v);
  }
  camera_.f_mm = e.principal_distance_mm;
  camera_.ox_mm = e.detector_origin_x_mm;
  camera_.oy_mm = e.detector_origin_y_mm;
  camera_.cos_theta = std::cos(e.detector_rotation_rad);
  camera_.sin_theta = std::sin(e.detector_rotation_rad);
  camera_.pitch_mm = e.detector_pitch_mm;
  const Eigen::Matrix3d R = e.camera_to_body.normalized().toRotationMatrix();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) camera_.R_cb[3 * i + j] = R(i, j);
    camera_.c_b[i] = e.perspective_centre_body_m[i];
  }
  info_ = Params();
}

std::vector<ParamInfo> PushbroomEphemerisModel::Params() {
  std::vector<ParamInfo> info;
  const char* axes[3] = {"roll", "pitch", "yaw"};
  const char* xyz[3] = {"dX", "dY", "dZ"};
  for (int k = 0; k < 3; ++k) {
    info.push_back({xyz[k], "m", 0.0, true,
                    std::string("sensor position offset, ECEF ") + "XYZ"[k], ParamScope::kImage});
  }
  for (int k = 0; k < 3; ++k) {
    info.push_back({axes[k], "rad", 0.0, true,
                    std::string("attitude offset about the body ") + "xyz"[k] + " axis",
                    ParamScope::kImage});
  }
  for (int k = 0; k < 3; ++k) {
    info.push_back({std::string(axes[k]) + "_rate", "rad/s", 0.0, false,
                    std::string("attitude drift about the body ") + "xyz"[k] +
                        " axis from the centre line's time",
                    ParamScope::kImage});
  }
  return info;
}

double PushbroomEphemerisModel::LineOfTime(double tau) const {
  return EphemerisKernel::LineOfTime(*this, tau);
}

double PushbroomEphemerisModel::TimeOfLine(double line) const {
  const auto& k = data_.line_times;
  size_t j = 0;
  while (j + 2 < k.size() && line > k[j + 1][0]) ++j;
  const double period = (k[j + 1][1] - k[j][1]) / (k[j + 1][0] - k[j][0]);
  return k[j][1] + (line - k[j][0]) * period;
}

ScanTimeStatus PushbroomEphemerisModel::SolveScanTime(const double* params,
                                                      const Eigen::Vector3d& x,
                                                      double* tau) const {
  for (int q = 0; q < kNumParams; ++q) {
    if (!std::isfinite(params[q])) return ScanTimeStatus::kBadParams;
  }
  if (!x.allFinite()) return ScanTimeStatus::kNoRoot;
  const Eigen::Vector3d X = ToEcef(x);
  return EphemerisKernel::Solve(*this, params, X.data(), tau);
}

void PushbroomEphemerisModel::SetObjectFrame(double lat0_rad, double lon0_rad, double h0_m) {
  const double sp = std::sin(lat0_rad), cp = std::cos(lat0_rad);
  const double sl = std::sin(lon0_rad), cl = std::cos(lon0_rad);
  GeographicLib::Geocentric::WGS84().Forward(lat0_rad * 180.0 / M_PI, lon0_rad * 180.0 / M_PI,
                                             h0_m, P0_[0], P0_[1], P0_[2]);
  R0_ << -sl, -sp * cl, cp * cl, cl, -sp * sl, cp * sl, 0.0, cp, sp;
  local_frame_ = true;
}

Eigen::Vector3d PushbroomEphemerisModel::ToEcef(const Eigen::Vector3d& x) const {
  return local_frame_ ? Eigen::Vector3d(P0_ + R0_ * x) : x;
}

Eigen::Vector3d PushbroomEphemerisModel::FromEcef(const Eigen::Vector3d& X) const {
  return local_frame_ ? Eigen::Vector3d(R0_.transpose() * (X - P0_)) : X;
}

// x' and its derivatives w.r.t. ECEF turned into those w.r.t. the object
// frame: F_x R0, R0ᵀ F_xx R0 (x' is the same).
void PushbroomEphemerisModel::ToObjectFrame(Order order, TakingDerivatives* d) const {
  if (!local_frame_ || order == Order::kValue) return;
  d->F_x = d->F_x * R0_;
  d->tau_x = d->tau_x * R0_;
  if (order == Order::kSecond) {
    for (int k = 0; k < 2; ++k) d->F_xx[k] = R0_.transpose() * d->F_xx[k] * R0_;
    d->R_F = d->F_xx;
    d->tau_xx = R0_.transpose() * d->tau_xx * R0_;
  }
}

bool PushbroomEphemerisModel::Project(const double* params, const Eigen::Vector3d& x,
                                      Eigen::Vector2d* out) const {
  double tau;
  if (SolveScanTime(params, x, &tau) != ScanTimeStatus::kOk) return false;
  const Eigen::Vector3d X = ToEcef(x);
  return EphemerisKernel::LineSample(*this, params, X.data(), tau, out);
}

bool PushbroomEphemerisModel::Evaluate(const double* params, const Eigen::Vector3d& x,
                                       Order order, TakingDerivatives* d) const {
  for (int q = 0; q < kNumParams; ++q) {
    if (!std::isfinite(params[q])) return false;
  }
  if (!EphemerisKernel::Analytic(*this, params, ToEcef(x), order, d)) return false;
  ToObjectFrame(order, d);
  return true;
}

bool PushbroomEphemerisModel::EvaluateAtTau(const double* params, const Eigen::Vector3d& x,
                                            double tau, Order order,
                                            TakingDerivatives* d) const {
  for (int q = 0; q < kNumParams; ++q) {
    if (!std::isfinite(params[q])) return false;
  }
  if (!EphemerisKernel::Analytic(*this, params, ToEcef(x), order, d, &tau)) return false;
  ToObjectFrame(order, d);
  return true;
}

bool PushbroomEphemerisModel::EvaluateAutodiff(const double* params, const Eigen::Vector3d& x,
                                               Order order, TakingDerivatives* d) const {
  for (int q = 0; q < kNumParams; ++q) {
    if (!std::isfinite(params[q])) return false;
  }
  if (!EphemerisKernel::Generated(*this, params, ToEcef(x), order, d)) return false;
  ToObjectFrame(order, d);
  return true;
}

bool PushbroomEphemerisModel::ProjectionCentre(const double* params, Eigen::Vector3d* eye,
                                               ParamJacobian<3>* eye_p) const {
  double P[3], V[3], Rb[9], off[3];
  EphemerisKernel::Position(*this, tau_ref_, P, V);
  EphemerisKernel::Attitude(*this, tau_ref_, Rb);
  MatVec(Rb, camera_.c_b, off);
  Eigen::Vector3d C;
  for (int k = 0; k < 3; ++k) C[k] = P[k] + off[k] + params[kDX + k];
  *eye = FromEcef(C);
  if (eye_p != nullptr) {
    eye_p->setZero(3, kNumParams);
    const Eigen::Matrix3d to_frame =
        local_frame_ ? Eigen::Matrix3d(R0_.transpose()) : Eigen::Matrix3d(Eigen::Matrix3d::Identity());
    for (int k = 0; k < 3; ++k) eye_p->block<3, 1>(0, kDX + k) = to_frame.col(k);
  }
  return true;
}

bool PushbroomEphemerisModel::SetProjectionCentre(double* params,
                                                  const Eigen::Vector3d& eye) const {
  std::vector<double> zero(kNumParams, 0.0);
  Eigen::Vector3d base;
  ProjectionCentre(zero.data(), &base, nullptr);
  const Eigen::Vector3d shift = ToEcef(eye) - ToEcef(base);
  for (int k = 0; k < 3; ++k) params[kDX + k] = shift[k];
  return true;
}

bool PushbroomEphemerisModel::InFront(const double* params, const Eigen::Vector3d& x) const {
  double tau;
  return SolveScanTime(params, x, &tau) == ScanTimeStatus::kOk;
}

bool PushbroomEphemerisModel::CheckParams(const double* params, std::string* error) const {
  for (int q = 0; q < kNumParams; ++q) {
    if (!std::isfinite(params[q])) {
      *error = "pushbroom-ephemeris parameter " + info_[q].name + " is not finite";
      return false;
    }
  }
  for (int k = kRoll; k <= kYaw; ++k) {
    if (std::abs(params[k]) > 0.1) {
      *error = "pushbroom-ephemeris attitude offset " + info_[k].name +
               " must be a small correction (|.| <= 0.1 rad), got " + std::to_string(params[k]);
      return false;
    }
  }
  return true;
}

bool PushbroomEphemerisModel::ImageToGround(const double* params, double line, double sample,
                                            double h_m, Eigen::Vector3d* x) const {
  const GeographicLib::Geocentric& earth = GeographicLib::Geocentric::WGS84();
  const double tau = TimeOfLine(line);
  if (!(tau >= tau_min_ && tau <= tau_max_)) return false;
  // The geometric ray of the detector sample at τ (no aberration).
  State<double> s;
  const double origin[3] = {0.0, 0.0, 0.0};
  EphemerisKernel::Compute(*this, params, origin, tau, &s);
  const double ex = camera_.ox_mm + sample * camera_.pitch_mm * camera_.sin_theta;
  const double ey = camera_.oy_mm - sample * camera_.pitch_mm * camera_.cos_theta;
  const double v_cam[3] = {ex, ey, camera_.f_mm};
  double v[3];
  MatVec(s.M, v_cam, v);
  // Ellipsoid raised by h: (X² + Y²)/(a + h)² + Z²/(b + h)² = 1.
  const double a = earth.EquatorialRadius() + h_m;
  const double b = earth.EquatorialRadius() * (1.0 - earth.Flattening()) + h_m;
  const double w[3] = {1.0 / (a * a), 1.0 / (a * a), 1.0 / (b * b)};
  double A = 0.0, B = 0.0, Cq = -1.0;
  for (int k = 0; k < 3; ++k) {
    A += w[k] * v[k] * v[k];
    B += 2.0 * w[k] * v[k] * s.C[k];
    Cq += w[k] * s.C[k] * s.C[k];
  }
  const double disc = B * B - 4.0 * A * Cq;
  if (!(disc >= 0.0)) return false;
  const double lambda = (-B - std::sqrt(disc)) / (2.0 * A);
  if (!(lambda > 0.0)) return false;
  Eigen::Vector3d X(s.C[0] + lambda * v[0], s.C[1] + lambda * v[1], s.C[2] + lambda * v[2]);
  // Newton on (east, north) at height h until Project(X) = (line, sample).
  const Eigen::Vector2d target(line, sample);
  for (int iter = 0; iter < 20; ++iter) {
    double lat, lon, h;
    earth.Reverse(X[0], X[1], X[2], lat, lon, h);
    earth.Forward(lat, lon, h_m, X[0], X[1], X[2]);
    TakingDerivatives d;
    if (!EphemerisKernel::Analytic(*this, params, X, Order::kFirst, &d)) return false;
    const Eigen::Vector2d residual = target - d.xp;
    // 1e-7 px: ECEF rounding (~1e-9 m) alone is ~2e-9 px.
    if (residual.norm() < 1e-7) {
      *x = FromEcef(X);
      return true;
    }
    const double sl = std::sin(lat * M_PI / 180.0), cl = std::cos(lat * M_PI / 180.0);
    const double so = std::sin(lon * M_PI / 180.0), co = std::cos(lon * M_PI / 180.0);
    Eigen::Matrix<double, 3, 2> EN;
    EN << -so, -sl * co, co, -sl * so, 0.0, cl;
    const Eigen::Matrix2d J = d.F_x * EN;
    const Eigen::Vector2d step = J.fullPivLu().solve(residual);
    if (!step.allFinite()) return false;
    X += EN * step;
  }
  return false;
}

}  // namespace uniat::models
