// Models written as ONE templated kernel: value, Jacobians and second
// derivatives are generated with Ceres Jets (nested Jets for the Hessian).
//
// Include this header only from a model's .cc file (or a plugin's): it
// instantiates Jet arithmetic, which is slow to compile.
//
// A transform (U) kernel:
//   struct MyTransformKernel {
//     static constexpr const char* kName = "my-transform";
//     static constexpr const char* kDescription = "one line for people";
//     static constexpr int kNumParams = 2;
//     static constexpr bool kUsesEye = false;   // depends on the projection centre?
//     static constexpr bool kIsAffine = false;  // U_XX ≡ 0?
//     static std::vector<ParamInfo> Params();   // kNumParams entries
//     template <typename T>                     // double or ceres::Jet
//     static bool Apply(const T* p, const T* eye, const T* Xbar, T* x);
//   };
//   using MyTransform = GeneratedTransform<MyTransformKernel>;
//
// A taking (F) kernel:
//   kName, kDescription, kNumParams, Params() as above, and
//     static constexpr bool kHasRatio;          // central-perspective-like?
//     template <typename T> static bool Project(const T* p, const T* x, T* xp);
//     template <typename T> static bool Denominator(const T* p, const T* x, T* xi);  // if kHasRatio
//     template <typename T> static bool ProjectionCentre(const T* p, T* eye);
//
// A correction (G) kernel:
//   kName, kDescription, kNumParams, Params(), and
//     template <typename T> static bool Apply(const T* p, const T* xp, T* xpk);

#ifndef UNIAT_MODELS_GENERATED_MODEL_H_
#define UNIAT_MODELS_GENERATED_MODEL_H_

#include <algorithm>
#include <vector>

#include <ceres/jet.h>

#include "models/model.h"

namespace uniat::models {
namespace generated {

template <int N>
using Jet = ceres::Jet<double, (N > 0 ? N : 1)>;

// A Jet of Jets: out.a.a value, out.a.v[i] = out.v[i].a gradient,
// out.v[i].v[j] Hessian.
template <int N>
using Jet2 = ceres::Jet<ceres::Jet<double, N>, N>;

template <int N>
Jet2<N> SeedJet2(double value, int i) {
  Jet2<N> j;
  j.a = ceres::Jet<double, N>(value, i);
  j.v.setZero();
  j.v[i] = ceres::Jet<double, N>(1.0);
  return j;
}

template <int N>
Jet2<N> ConstantJet2(double value) {
  Jet2<N> j;
  j.a = ceres::Jet<double, N>(value);
  j.v.setZero();
  return j;
}

}  // namespace generated

// ---------------------------------------------------------------------------
template <class Kernel>
class GeneratedTransform : public ObjectTransform {
 public:
  static constexpr int kNumParams = Kernel::kNumParams;
  static constexpr int kEyeDims = Kernel::kUsesEye ? 3 : 0;
  static_assert(kNumParams <= kMaxModelParams, "too many parameters");

  GeneratedTransform() : info_(Kernel::Params()) {}
  std::string name() const override { return Kernel::kName; }
  std::string description() const override { return Kernel::kDescription; }
  const std::vector<ParamInfo>& params_info() const override { return info_; }
  bool uses_eye() const override { return Kernel::kUsesEye; }
  bool is_affine() const override { return Kernel::kIsAffine; }

  bool Apply(const double* params, const double* eye, const Eigen::Vector3d& Xbar,
             Eigen::Vector3d* x) const override {
    return Kernel::template Apply<double>(params, EyeOrZero(eye), Xbar.data(), x->data());
  }

  bool Evaluate(const double* params, const double* eye, const Eigen::Vector3d& Xbar,
                Order order, TransformDerivatives* d) const override {
    return EvaluateGenerated(params, eye, Xbar, order, d);
  }
  bool EvaluateAutodiff(const double* params, const double* eye, const Eigen::Vector3d& Xbar,
                        Order order, TransformDerivatives* d) const override {
    return EvaluateGenerated(params, eye, Xbar, order, d);
  }

  // The generated evaluation, also for models that override Evaluate
  // analytically (their tests compare against it).
  static bool EvaluateGenerated(const double* params, const double* eye,
                                const Eigen::Vector3d& Xbar, Order order,
                                TransformDerivatives* d) {
    eye = EyeOrZero(eye);
    if (order == Order::kValue) {
      return Kernel::template Apply<double>(params, eye, Xbar.data(), d->x.data());
    }
    // Parameters and eye: one forward pass (with the input too for kFirst).
    constexpr int kN = 3 + kNumParams + kEyeDims;
    using J = generated::Jet<kN>;
    J Xj[3], pj[kNumParams > 0 ? kNumParams : 1], ej[3], xj[3];
    for (int i = 0; i < 3; ++i) Xj[i] = J(Xbar[i], i);
    for (int q = 0; q < kNumParams; ++q) pj[q] = J(params[q], 3 + q);
    for (int i = 0; i < 3; ++i) {
      ej[i] = kEyeDims ? J(eye[i], 3 + kNumParams + i) : J(eye[i]);
    }
    if (!Kernel::template Apply<J>(pj, ej, Xj, xj)) return false;
    d->U_p.resize(3, kNumParams);
    for (int m = 0; m < 3; ++m) {
      d->x[m] = xj[m].a;
      for (int i = 0; i < 3; ++i) d->U_X(m, i) = xj[m].v[i];
      for (int q = 0; q < kNumParams; ++q) d->U_p(m, q) = xj[m].v[3 + q];
      for (int i = 0; i < 3; ++i) d->U_eye(m, i) = kEyeDims ? xj[m].v[3 + kNumParams + i] : 0.0;
    }
    if (order == Order::kFirst) return true;
    if constexpr (Kernel::kIsAffine) {
      for (auto& h : d->U_XX) h.setZero();
      return true;
    } else {
      using J2 = generated::Jet2<3>;
      J2 X2[3], p2[kNumParams > 0 ? kNumParams : 1], e2[3], x2[3];
      for (int i = 0; i < 3; ++i) X2[i] = generated::SeedJet2<3>(Xbar[i], i);
      for (int q = 0; q < kNumParams; ++q) p2[q] = generated::ConstantJet2<3>(params[q]);
      for (int i = 0; i < 3; ++i) e2[i] = generated::ConstantJet2<3>(eye[i]);
      if (!Kernel::template Apply<J2>(p2, e2, X2, x2)) return false;
      for (int m = 0; m < 3; ++m) {
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 3; ++j) d->U_XX[m](i, j) = x2[m].v[i].v[j];
        }
      }
      return true;
    }
  }

 private:
  static const double* EyeOrZero(const double* eye) {
    static const double kZero[3] = {0.0, 0.0, 0.0};
    return eye != nullptr ? eye : kZero;
  }
  std::vector<ParamInfo> info_;
};

// ---------------------------------------------------------------------------
template <class Kernel>
class GeneratedTakingModel : public TakingModel {
 public:
  static constexpr int kNumParams = Kernel::kNumParams;
  static_assert(kNumParams <= kMaxModelParams, "too many parameters");

  GeneratedTakingModel() : info_(Kernel::Params()) {}
  std::string name() const override { return Kernel::kName; }
  std::string description() const override { return Kernel::kDescription; }
  const std::vector<ParamInfo>& params_info() const override { return info_; }

  bool Project(const double* params, const Eigen::Vector3d& x,
               Eigen::Vector2d* xp) const override {
    return Kernel::template Project<double>(params, x.data(), xp->data());
  }

  bool Evaluate(const double* params, const Eigen::Vector3d& x, Order order,
                TakingDerivatives* d) const override {
    return EvaluateGenerated(params, x, order, d);
  }
  bool EvaluateAutodiff(const double* params, const Eigen::Vector3d& x, Order order,
                        TakingDerivatives* d) const override {
    return EvaluateGenerated(params, x, order, d);
  }

  bool ProjectionCentre(const double* params, Eigen::Vector3d* eye,
                        ParamJacobian<3>* eye_p) const override {
    using J = generated::Jet<kNumParams>;
    J pj[kNumParams > 0 ? kNumParams : 1], ej[3];
    for (int q = 0; q < kNumParams; ++q) pj[q] = J(params[q], q);
    if (!Kernel::template ProjectionCentre<J>(pj, ej)) return false;
    if (eye_p != nullptr) eye_p->resize(3, kNumParams);
    for (int m = 0; m < 3; ++m) {
      (*eye)[m] = ej[m].a;
      if (eye_p != nullptr) {
        for (int q = 0; q < kNumParams; ++q) (*eye_p)(m, q) = ej[m].v[q];
      }
    }
    return true;
  }

  // For a kernel whose centre has three parameters of its own (∂eye/∂p an
  // identity column each, as X0 Y0 Z0 of a frame camera): moves them by
  // eye − ProjectionCentre and checks the result.
  bool SetProjectionCentre(double* params, const Eigen::Vector3d& eye) const override {
    Eigen::Vector3d now;
    ParamJacobian<3> eye_p;
    if (!ProjectionCentre(params, &now, &eye_p)) return false;
    int column[3] = {-1, -1, -1};
    for (int q = 0; q < kNumParams; ++q) {
      for (int m = 0; m < 3; ++m) {
        const Eigen::Vector3d unit = Eigen::Vector3d::Unit(m);
        if (column[m] < 0 && (eye_p.col(q) - unit).cwiseAbs().maxCoeff() == 0.0) column[m] = q;
      }
    }
    if (column[0] < 0 || column[1] < 0 || column[2] < 0) return false;
    for (int m = 0; m < 3; ++m) params[column[m]] += eye[m] - now[m];
    if (!ProjectionCentre(params, &now, nullptr)) return false;
    return (now - eye).norm() <= 1e-9 * std::max(1.0, eye.norm());
  }

  static bool EvaluateGenerated(const double* params, const Eigen::Vector3d& x, Order order,
                                TakingDerivatives* d) {
    if (order == Order::kValue) {
      return Kernel::template Project<double>(params, x.data(), d->xp.data());
    }
    constexpr int kN = 3 + kNumParams;
    using J = generated::Jet<kN>;
    J xj[3], pj[kNumParams > 0 ? kNumParams : 1], outj[2];
    for (int i = 0; i < 3; ++i) xj[i] = J(x[i], i);
    for (int q = 0; q < kNumParams; ++q) pj[q] = J(params[q], 3 + q);
    if (!Kernel::template Project<J>(pj, xj, outj)) return false;
    d->F_p.resize(2, kNumParams);
    for (int k = 0; k < 2; ++k) {
      d->xp[k] = outj[k].a;
      for (int i = 0; i < 3; ++i) d->F_x(k, i) = outj[k].v[i];
      for (int q = 0; q < kNumParams; ++q) d->F_p(k, q) = outj[k].v[3 + q];
    }
    d->has_ratio = Kernel::kHasRatio;
    d->has_tau = false;  // a generated kernel has no implicit variable
    if (order == Order::kFirst) return true;

    using J2 = generated::Jet2<3>;
    J2 x2[3], p2[kNumParams > 0 ? kNumParams : 1], out2[2];
    for (int i = 0; i < 3; ++i) x2[i] = generated::SeedJet2<3>(x[i], i);
    for (int q = 0; q < kNumParams; ++q) p2[q] = generated::ConstantJet2<3>(params[q]);
    if (!Kernel::template Project<J2>(p2, x2, out2)) return false;
    for (int k = 0; k < 2; ++k) {
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) d->F_xx[k](i, j) = out2[k].v[i].v[j];
      }
    }
    if constexpr (Kernel::kHasRatio) {
      J2 xi2;
      if (!Kernel::template Denominator<J2>(p2, x2, &xi2)) return false;
      d->xi = xi2.a.a;
      for (int i = 0; i < 3; ++i) {
        d->xi_x[i] = xi2.v[i].a;
        for (int j = 0; j < 3; ++j) d->xi_xx(i, j) = xi2.v[i].v[j];
      }
      if (d->xi == 0.0) return false;
      for (int k = 0; k < 2; ++k) {
        const Eigen::Matrix3d sym = d->F_x.row(k).transpose() * d->xi_x;
        d->R_F[k] = d->F_xx[k] + (sym + sym.transpose()) / d->xi;
      }
    } else {
      d->xi = 1.0;
      d->xi_x.setZero();
      d->xi_xx.setZero();
      d->R_F = d->F_xx;
    }
    return true;
  }

 private:
  std::vector<ParamInfo> info_;
};

// ---------------------------------------------------------------------------
template <class Kernel>
class GeneratedCorrection : public ImageCorrection {
 public:
  static constexpr int kNumParams = Kernel::kNumParams;
  static_assert(kNumParams <= kMaxModelParams, "too many parameters");

  GeneratedCorrection() : info_(Kernel::Params()) {}
  std::string name() const override { return Kernel::kName; }
  std::string description() const override { return Kernel::kDescription; }
  const std::vector<ParamInfo>& params_info() const override { return info_; }

  bool Apply(const double* params, const Eigen::Vector2d& xp,
             Eigen::Vector2d* xpk) const override {
    return Kernel::template Apply<double>(params, xp.data(), xpk->data());
  }

  bool Evaluate(const double* params, const Eigen::Vector2d& xp, Order order,
                CorrectionDerivatives* d) const override {
    return EvaluateGenerated(params, xp, order, d);
  }
  bool EvaluateAutodiff(const double* params, const Eigen::Vector2d& xp, Order order,
                        CorrectionDerivatives* d) const override {
    return EvaluateGenerated(params, xp, order, d);
  }

  static bool EvaluateGenerated(const double* params, const Eigen::Vector2d& xp, Order order,
                                CorrectionDerivatives* d) {
    if (order == Order::kValue) {
      return Kernel::template Apply<double>(params, xp.data(), d->xpk.data());
    }
    constexpr int kN = 2 + kNumParams;
    using J = generated::Jet<kN>;
    J xj[2], pj[kNumParams > 0 ? kNumParams : 1], outj[2];
    for (int i = 0; i < 2; ++i) xj[i] = J(xp[i], i);
    for (int q = 0; q < kNumParams; ++q) pj[q] = J(params[q], 2 + q);
    if (!Kernel::template Apply<J>(pj, xj, outj)) return false;
    d->G_p.resize(2, kNumParams);
    for (int k = 0; k < 2; ++k) {
      d->xpk[k] = outj[k].a;
      for (int i = 0; i < 2; ++i) d->G_xp(k, i) = outj[k].v[i];
      for (int q = 0; q < kNumParams; ++q) d->G_p(k, q) = outj[k].v[2 + q];
    }
    if (order == Order::kFirst) return true;
    using J2 = generated::Jet2<2>;
    J2 x2[2], p2[kNumParams > 0 ? kNumParams : 1], out2[2];
    for (int i = 0; i < 2; ++i) x2[i] = generated::SeedJet2<2>(xp[i], i);
    for (int q = 0; q < kNumParams; ++q) p2[q] = generated::ConstantJet2<2>(params[q]);
    if (!Kernel::template Apply<J2>(p2, x2, out2)) return false;
    for (int k = 0; k < 2; ++k) {
      for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < 2; ++j) d->G_xpxp[k](i, j) = out2[k].v[i].v[j];
      }
    }
    return true;
  }

 private:
  std::vector<ParamInfo> info_;
};

}  // namespace uniat::models

#endif  // UNIAT_MODELS_GENERATED_MODEL_H_
