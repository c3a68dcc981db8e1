#include "models/rotation.h"

#include <algorithm>
#include <cmath>

namespace uniat::models {

void OmegaPhiKappaFromRotation(const double* R, double* omega, double* phi, double* kappa) {
  const double r13 = std::clamp(R[2], -1.0, 1.0);
  *phi = std::asin(r13);
  const double cos_phi = std::sqrt(std::max(0.0, 1.0 - r13 * r13));
  if (cos_phi > 1e-12) {
    *omega = std::atan2(-R[5], R[8]);
    *kappa = std::atan2(-R[1], R[0]);
  } else {
    // Gimbal lock: R = R_ω R_φ(±π/2) R_κ depends on ω ± κ only; put it into ω.
    *kappa = 0.0;
    *omega = std::atan2(R[7], R[4]);
  }
}

void OmegaPhiKappaFromQuaternion(const double* q, double* omega, double* phi, double* kappa) {
  double R[9];
  RotationFromQuaternion(q, R);
  OmegaPhiKappaFromRotation(R, omega, phi, kappa);
}

}  // namespace uniat::models
