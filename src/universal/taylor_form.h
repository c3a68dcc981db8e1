// The universal Taylor form of F∘U around a segment centre X̄0 (paper
// eqs. 10, 13, 14; ../shared/DESIGN.md "The universal Taylor form"):
//
//   x' = x'0 + ξ0/(ξ0 + dξ) · (K·dX̄ + ½ dX̄ᵀ R dX̄),   dX̄ = X̄ − X̄0,
//   dξ = ξ_lin·dX̄ + ½ dX̄ᵀ ξ_quad dX̄
//
// x'0 (xp0): F(U(X̄0)); K: the first-derivative matrix ∂x'/∂X̄ (2×3);
// R[k]: the second-order term (symmetric 3×3 per image coordinate, eq. 13);
// ξ0 (xi0) and dξ (dxi): the denominator of a central-perspective-like F and
// its change through U, which carries U's second-order term (ξ_quad).
// For F without a denominator ξ0/(ξ0+dξ) ≡ 1 and R is the full Hessian.
//
// For a frame camera in a cartesian (affine) object system R = 0 and the form
// is exact for every dX̄ (the "rigid solution"); R is then skipped.

#ifndef UNIAT_UNIVERSAL_TAYLOR_FORM_H_
#define UNIAT_UNIVERSAL_TAYLOR_FORM_H_

#include <array>

#include <Eigen/Core>

#include "universal/chain.h"

namespace uniat::models {

struct TaylorSegment {
  Eigen::Vector3d Xbar0 = Eigen::Vector3d::Zero();  // X̄0, the segment centre (object units)
  Eigen::Vector2d xp0 = Eigen::Vector2d::Zero();    // x'0 (camera units)
  Eigen::Matrix<double, 2, 3> K = Eigen::Matrix<double, 2, 3>::Zero();
  std::array<Eigen::Matrix3d, 2> R = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()};
  bool has_R = false;      // false: R ≡ 0, skipped
  bool has_ratio = false;  // false: ξ0/(ξ0 + dξ) ≡ 1
  double xi0 = 1.0;        // ξ0
  Eigen::RowVector3d xi_lin = Eigen::RowVector3d::Zero();  // dξ linear coefficients
  Eigen::Matrix3d xi_quad = Eigen::Matrix3d::Zero();       // dξ quadratic coefficients
  bool has_xi_quad = false;
  // False for a hole: a box where the chain is undefined
  // at every sample (e.g. behind an oblique camera); Evaluate refuses it.
  bool valid = true;
  // True when the form is exact for every X̄ (affine U, no second-order
  // term, the rigid solution): it then holds even behind the camera, where
  // ξ changes sign, and only ξ0 + dξ = 0 is refused.
  bool exact = false;
  // U's second-order expansion at X̄0 (x0 = U(X̄0), U_X, U_XX), for chains
  // whose U is not the identity: x = U(X̄) without evaluating U (the
  // universal residual's parameter Jacobian of F needs x, not its U).
  bool has_U = false;
  Eigen::Vector3d x0 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d U_X = Eigen::Matrix3d::Identity();
  std::array<Eigen::Matrix3d, 3> U_XX = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero(),
                                         Eigen::Matrix3d::Zero()};

  // The form of F's implicit variable τ (the pushbroom's scan time; paper
  // eq. 12), with the image coordinates' denominator where they have one:
  //   τ ≈ τ0 + ξ0/(ξ0 + dξ) · (τ_X·dX̄ + ½ dX̄ᵀ R_τ dX̄),
  //   R_τ = τ_XX + (τ_Xᵀ ξ_X + ξ_Xᵀ τ_X)/ξ0   (τ_XX without a ratio),
  // as accurate as the line the form gives. The universal residual evaluates
  // F's parameter Jacobian at this τ without solving for it per observation
  // (TakingModel::EvaluateAtTau).
  bool has_tau = false;
  double tau0 = 0.0;
  Eigen::RowVector3d tau_X = Eigen::RowVector3d::Zero();
  Eigen::Matrix3d tau_R = Eigen::Matrix3d::Zero();  // R_τ

  double PredictTau(const Eigen::Vector3d& Xbar) const {
    const Eigen::Vector3d dX = Xbar - Xbar0;
    const double q = tau_X.dot(dX) + 0.5 * dX.dot(tau_R * dX);
    if (!has_ratio) return tau0 + q;
    double dxi = xi_lin.dot(dX);
    if (has_xi_quad) dxi += 0.5 * dX.dot(xi_quad * dX);
    return tau0 + xi0 / (xi0 + dxi) * q;
  }

  // x ≈ U(X̄) from the expansion (X̄ itself for the identity).
  Eigen::Vector3d ApproximateU(const Eigen::Vector3d& Xbar) const {
    if (!has_U) return Xbar;
    const Eigen::Vector3d dX = Xbar - Xbar0;
    Eigen::Vector3d x = x0 + U_X * dX;
    for (int m = 0; m < 3; ++m) x[m] += 0.5 * dX.dot(U_XX[m] * dX);
    return x;
  }

  // The segment of `chain` at X̄0 (F∘U and its second derivatives there).
  static bool Build(const ImageChain& chain, const Eigen::Vector3d& Xbar0, TaylorSegment* segment);
  // The segment at `previous`'s centre after only F's parameters changed
  // (U's are those `previous` was formed with, and U has no viewpoint): F
  // at previous's x0 through its U expansion; U is not evaluated again (a
  // map projection's Hessian is ~30 chain evaluations). Build where
  // previous has no U.
  static bool Reform(const ImageChain& chain, const TaylorSegment& previous,
                     TaylorSegment* segment);
  // The segment at X̄0 from F∘U's derivatives there (kSecond).
  static bool FromDerivatives(const ImageChain& chain, const Eigen::Vector3d& Xbar0,
                              const IdealDerivatives& d, TaylorSegment* segment);

  // The form's denominator ratio (ξ0 + dξ)/ξ0 below which a point counts as
  // at the horizon and the form refuses it.
  static constexpr double kMinDenominatorRatio = 0.05;

  // x' at X̄. False near the horizon (ξ0 + dξ nearly zero or of the other
  // sign), unless the form is exact.
  bool Evaluate(const Eigen::Vector3d& Xbar, Eigen::Vector2d* xp) const {
    if (!valid) return false;
    const Eigen::Vector3d dX = Xbar - Xbar0;
    Eigen::Vector2d q = K * dX;
    if (has_R) {
      q[0] += 0.5 * dX.dot(R[0] * dX);
      q[1] += 0.5 * dX.dot(R[1] * dX);
    }
    if (!has_ratio) {
      *xp = xp0 + q;
      return true;
    }
    double dxi = xi_lin.dot(dX);
    if (has_xi_quad) dxi += 0.5 * dX.dot(xi_quad * dX);
    const double denominator = xi0 + dxi;
    if (!Admissible(denominator)) return false;
    *xp = xp0 + (xi0 / denominator) * q;
    return true;
  }

  bool Admissible(double denominator) const {
    return exact ? denominator != 0.0 : denominator / xi0 > kMinDenominatorRatio;
  }

  // x' and its Jacobian ∂x'/∂X̄ (2×3, row-major into J) at X̄.
  bool EvaluateWithJacobian(const Eigen::Vector3d& Xbar, Eigen::Vector2d* xp,
                            Eigen::Matrix<double, 2, 3>* J) const;

  // ∂x'/∂(U and F parameters) of `chain` at X̄ for a point this segment
  // covers, as the universal residual takes it: the chain at the point — F
  // at the segment's τ where F has an implicit variable (no iteration), and
  // F alone at the segment's x ≈ U(X̄) where `u_fixed` (U has neither free
  // parameters nor a viewpoint: its columns are zero).
  bool IdealParamJacobian(const ImageChain& chain, const Eigen::Vector3d& Xbar, bool u_fixed,
                          ChainParamJacobian<2>* J_p) const;
};

}  // namespace uniat::models

#endif  // UNIAT_UNIVERSAL_TAYLOR_FORM_H_
