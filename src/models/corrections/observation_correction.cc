#include "models/corrections/observation_correction.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace uniat::models {

bool ObservationCorrection::Apply(const double* params, const Eigen::Vector2d& xp,
                                  Eigen::Vector2d* xpk) const {
  CorrectionDerivatives d;
  if (!Invert(params, xp, /*autodiff=*/false, Order::kValue, &d)) return false;
  *xpk = d.xpk;
  return true;
}

bool ObservationCorrection::Evaluate(const double* params, const Eigen::Vector2d& xp,
                                     Order order, CorrectionDerivatives* d) const {
  return Invert(params, xp, /*autodiff=*/false, order, d);
}

bool ObservationCorrection::EvaluateAutodiff(const double* params, const Eigen::Vector2d& xp,
                                             Order order, CorrectionDerivatives* d) const {
  return Invert(params, xp, /*autodiff=*/true, order, d);
}

bool ObservationCorrection::Invert(const double* params, const Eigen::Vector2d& xp,
                                   bool autodiff, Order order, CorrectionDerivatives* d) const {
  auto evaluate_B = [&](const Eigen::Vector2d& at, Order o, CorrectionDerivatives* b) {
    return autodiff ? EvaluateObservationAutodiff(params, at, o, b)
                    : EvaluateObservation(params, at, o, b);
  };
  // What rounding allows: B(x'_k) is a sum of terms of size |x'|.
  const double tolerance =
      std::max(kInverseTolerance, 16.0 * std::numeric_limits<double>::epsilon() * xp.norm());
  CorrectionDerivatives b;
  if (!evaluate_B(xp, Order::kValue, &b)) return false;
  Eigen::Vector2d xk = xp - (b.xpk - xp);
  bool converged = false;
  for (int it = 0; it < kMaxInverseIterations; ++it) {
    if (!evaluate_B(xk, Order::kFirst, &b)) return false;
    const Eigen::Vector2d f = b.xpk - xp;
    if (!(b.G_xp.determinant() > 0.0)) return false;  // singular or folded
    if (f.norm() <= tolerance) {
      converged = true;
      break;
    }
    xk -= b.G_xp.inverse() * f;
    if (!xk.allFinite()) return false;
  }
  if (!converged) return false;
  d->xpk = xk;
  if (order == Order::kValue) return true;
  if (order == Order::kSecond && !evaluate_B(xk, Order::kSecond, &b)) return false;
  const Eigen::Matrix2d J_inv = b.G_xp.inverse();
  d->G_xp = J_inv;
  const int np = num_params();
  d->G_p.resize(2, np);
  if (np > 0) d->G_p = -J_inv * b.G_p.leftCols(np);
  if (order == Order::kFirst) return true;
  for (int k = 0; k < 2; ++k) d->G_xpxp[k].setZero();
  for (int m = 0; m < 2; ++m) {
    const Eigen::Matrix2d T = J_inv.transpose() * b.G_xpxp[m] * J_inv;
    for (int k = 0; k < 2; ++k) d->G_xpxp[k] -= J_inv(k, m) * T;
  }
  return true;
}

}  // namespace uniat::models
