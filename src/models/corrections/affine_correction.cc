#include "models/corrections/affine_correction.h"

#include "models/generated_model.h"

namespace uniat::models {

AffineCorrection::AffineCorrection()
    : info_({
          {"a0", "iu", 0.0, false, "x'_k offset (observed units)"},
          {"a1", "1", 1.0, false, "∂x'_k/∂x' (observed per camera unit)"},
          {"a2", "1", 0.0, false, "∂x'_k/∂y'"},
          {"b0", "iu", 0.0, false, "y'_k offset (observed units)"},
          {"b1", "1", 0.0, false, "∂y'_k/∂x'"},
          {"b2", "1", 1.0, false, "∂y'_k/∂y'"},
      }) {}

bool AffineCorrection::Apply(const double* p, const Eigen::Vector2d& xp,
                             Eigen::Vector2d* xpk) const {
  return Kernel(p, xp.data(), xpk->data());
}

bool AffineCorrection::Evaluate(const double* p, const Eigen::Vector2d& xp, Order order,
                                CorrectionDerivatives* d) const {
  Kernel(p, xp.data(), d->xpk.data());
  if (order == Order::kValue) return true;
  d->G_xp << p[1], p[2], p[4], p[5];
  d->G_p.setZero(2, 6);
  d->G_p(0, 0) = 1.0;
  d->G_p(0, 1) = xp[0];
  d->G_p(0, 2) = xp[1];
  d->G_p(1, 3) = 1.0;
  d->G_p(1, 4) = xp[0];
  d->G_p(1, 5) = xp[1];
  for (auto& h : d->G_xpxp) h.setZero();
  return true;
}

namespace {

struct AffineKernel {
  static constexpr const char* kName = "affine";
  static constexpr const char* kDescription = "affine image correction";
  static constexpr int kNumParams = 6;
  static std::vector<ParamInfo> Params() { return AffineCorrection().params_info(); }
  template <typename T>
  static bool Apply(const T* p, const T* xp, T* xpk) {
    return AffineCorrection::Kernel(p, xp, xpk);
  }
};

}  // namespace

bool AffineCorrection::EvaluateAutodiff(const double* params, const Eigen::Vector2d& xp,
                                        Order order, CorrectionDerivatives* d) const {
  return GeneratedCorrection<AffineKernel>::EvaluateGenerated(params, xp, order, d);
}

}  // namespace uniat::models
