#include "models/rotation.h"

#include <algorithm>
#include <cmath>

namespace uniat::models {

void OmegaPhiKappaFromRotation(const double* R, double* omega, double* phi, double* kappa) {
  // φ from atan2 (asin loses half the digits near ±90°), κ from the first
  // row; then ω from R_ω = R·R_κᵀ·R_φᵀ, so that the three angles rebuild R to
  // rounding even where κ is ill-determined (near the gimbal lock only ω ± κ
  // is defined, and ω absorbs κ's error).
  *phi = std::atan2(R[2], std::hypot(R[5], R[8]));
  // At the lock itself (cos φ below 1e-14) κ is set to 0 and ω carries ω ± κ;
  // what that drops from R is below 1e-13.
  *kappa = std::hypot(R[0], R[1]) < 1e-14 ? 0.0 : std::atan2(-R[1], R[0]);
  const double ck = std::cos(*kappa), sk = std::sin(*kappa);
  // Column 2 of M = R·R_κᵀ·R_φᵀ is column 2 of R·R_κᵀ (R_φᵀ keeps the y
  // axis), and (M11, M21) = (cos ω, sin ω). R_κᵀ = [ck sk 0; −sk ck 0; 0 0 1].
  auto rk = [&](int row, int col) {  // (R·R_κᵀ)(row, col)
    const double* r = R + 3 * row;
    if (col == 0) return r[0] * ck - r[1] * sk;
    if (col == 1) return r[0] * sk + r[1] * ck;
    return r[2];
  };
  const double M11 = rk(1, 1);
  const double M21 = rk(2, 1);
  *omega = std::atan2(M21, M11);
}

void OmegaPhiKappaFromQuaternion(const double* q, double* omega, double* phi, double* kappa) {
  double R[9];
  RotationFromQuaternion(q, R);
  OmegaPhiKappaFromRotation(R, omega, phi, kappa);
}

}  // namespace uniat::models
