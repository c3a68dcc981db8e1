// The common part of observation-side ("backward") corrections
// (ImageCorrection::corrects_observation): a model defines the corrected
// point of an observation, x'_c = B(x'_k) (EvaluateObservation); this base
// gives the ideal -> observed direction every other user of G needs
// (object-to-image projection, simulation, footprints) as the inverse
// x'_k = B⁻¹(x'), by Newton's method:
//
//   x'_k ← x'_k − B_x⁻¹ · (B(x'_k) − x'),   from x'_k = x' − (B(x') − x'),
//
// until |B(x'_k) − x'| <= kInverseTolerance (1e-10 camera units: px or mm),
// or the rounding of |x'| where that is larger. Fails (false) after
// kMaxInverseIterations or where B_x is singular or folds (det B_x <= 0:
// beyond the radius where the distortion polynomial turns back).
//
// Derivatives of the inverse by the implicit function theorem, with
// J = ∂B/∂x'_k at the solution:
//   ∂x'_k/∂x' = J⁻¹,  ∂x'_k/∂p = −J⁻¹ · ∂B/∂p,
//   ∂²x'_k/∂x'_i∂x'_j = −Σ_m J⁻¹(·, m) · (J⁻ᵀ B_xx[m] J⁻¹)(i, j).

#ifndef UNIAT_MODELS_CORRECTIONS_OBSERVATION_CORRECTION_H_
#define UNIAT_MODELS_CORRECTIONS_OBSERVATION_CORRECTION_H_

#include "models/model.h"

namespace uniat::models {

class ObservationCorrection : public ImageCorrection {
 public:
  static constexpr double kInverseTolerance = 1e-10;  // camera units
  static constexpr int kMaxInverseIterations = 50;

  bool corrects_observation() const final { return true; }
  // x'_k = B⁻¹(x') by Newton.
  bool Apply(const double* params, const Eigen::Vector2d& xp,
             Eigen::Vector2d* xpk) const final;
  // The inverse with its derivatives (above).
  bool Evaluate(const double* params, const Eigen::Vector2d& xp, Order order,
                CorrectionDerivatives* d) const final;
  bool EvaluateAutodiff(const double* params, const Eigen::Vector2d& xp, Order order,
                        CorrectionDerivatives* d) const final;
  // The derivatives of B by autodiff (the reference for EvaluateObservation).
  virtual bool EvaluateObservationAutodiff(const double* params, const Eigen::Vector2d& xp_obs,
                                           Order order, CorrectionDerivatives* d) const {
    return EvaluateObservation(params, xp_obs, order, d);
  }

 private:
  bool Invert(const double* params, const Eigen::Vector2d& xp, bool autodiff, Order order,
              CorrectionDerivatives* d) const;
};

}  // namespace uniat::models

#endif  // UNIAT_MODELS_CORRECTIONS_OBSERVATION_CORRECTION_H_
