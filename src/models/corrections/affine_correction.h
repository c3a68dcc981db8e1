// Affine G (film deformation, pixel frame; ../shared/DESIGN.md "Affine G"):
//
//   x'_k = a0 + a1·x' + a2·y',   y'_k = b0 + b1·x' + b2·y'.
//
// In: x' (camera units). Out: x'_k (observed units, e.g. px with the row
// down: b2 < 0). Parameters (this order): a0 a1 a2 b0 b1 b2; the defaults are
// the identity.

#ifndef UNIAT_MODELS_AFFINE_CORRECTION_H_
#define UNIAT_MODELS_AFFINE_CORRECTION_H_

#include <vector>

#include "models/model.h"

namespace uniat::models {

class AffineCorrection final : public ImageCorrection {
 public:
  AffineCorrection();
  std::string name() const override { return "affine"; }
  std::string description() const override { return "affine image correction (film, pixel frame)"; }
  const std::vector<ParamInfo>& params_info() const override { return info_; }
  bool Apply(const double* params, const Eigen::Vector2d& xp,
             Eigen::Vector2d* xpk) const override;
  // Analytic; the Hessian is identically zero.
  bool Evaluate(const double* params, const Eigen::Vector2d& xp, Order order,
                CorrectionDerivatives* d) const override;
  // Generated from Kernel by Jets (the rigorous reference).
  bool EvaluateAutodiff(const double* params, const Eigen::Vector2d& xp, Order order,
                        CorrectionDerivatives* d) const override;

  template <typename T>
  static bool Kernel(const T* p, const T* xp, T* xpk) {
    xpk[0] = p[0] + p[1] * xp[0] + p[2] * xp[1];
    xpk[1] = p[3] + p[4] * xp[0] + p[5] * xp[1];
    return true;
  }

 private:
  std::vector<ParamInfo> info_;
};

}  // namespace uniat::models

#endif  // UNIAT_MODELS_AFFINE_CORRECTION_H_
