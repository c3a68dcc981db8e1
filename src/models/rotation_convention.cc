#include "models/rotation_convention.h"

#include <cmath>
#include <map>

#include <Eigen/Core>

#include "models/rotation.h"

namespace uniat::models {
namespace {

using Matrix = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

Matrix Omega(double w) {
  Matrix R;
  R << 1, 0, 0, 0, std::cos(w), -std::sin(w), 0, std::sin(w), std::cos(w);
  return R;
}
Matrix Phi(double p) {
  Matrix R;
  R << std::cos(p), 0, std::sin(p), 0, 1, 0, -std::sin(p), 0, std::cos(p);
  return R;
}
Matrix Kappa(double k) {
  Matrix R;
  R << std::cos(k), -std::sin(k), 0, std::sin(k), std::cos(k), 0, 0, 0, 1;
  return R;
}

}  // namespace

bool ParseRotationConvention(const std::string& text, RotationConvention* convention) {
  static const std::map<std::string, RotationConvention> kNames = {
      {"omega-phi-kappa", RotationConvention::kOmegaPhiKappa},
      {"phi-omega-kappa", RotationConvention::kPhiOmegaKappa},
      {"kappa-phi-omega", RotationConvention::kKappaPhiOmega}};
  auto it = kNames.find(text);
  if (it == kNames.end()) return false;
  *convention = it->second;
  return true;
}

std::string ToString(RotationConvention convention) {
  switch (convention) {
    case RotationConvention::kPhiOmegaKappa: return "phi-omega-kappa";
    case RotationConvention::kKappaPhiOmega: return "kappa-phi-omega";
    default: return "omega-phi-kappa";
  }
}

std::array<std::string, 3> AngleNames(RotationConvention convention) {
  switch (convention) {
    case RotationConvention::kPhiOmegaKappa: return {"phi", "omega", "kappa"};
    case RotationConvention::kKappaPhiOmega: return {"kappa", "phi", "omega"};
    default: return {"omega", "phi", "kappa"};
  }
}

void RotationFromAngles(RotationConvention convention, const double* a, double* R) {
  Eigen::Map<Matrix> M(R);
  switch (convention) {
    case RotationConvention::kPhiOmegaKappa:
      M = Phi(-a[0]) * Omega(a[1]) * Kappa(a[2]);
      return;
    case RotationConvention::kKappaPhiOmega:
      M = Kappa(a[0]) * Phi(a[1]) * Omega(a[2]);
      return;
    default:
      RotationFromOmegaPhiKappa(a[0], a[1], a[2], R);
  }
}

void AnglesFromRotation(RotationConvention convention, const double* R, double* a) {
  // R[3*i + j] = r_(i+1)(j+1); the middle angle by atan2 of its sine over the
  // cosine's two parts (full precision near ±90°).
  switch (convention) {
    case RotationConvention::kPhiOmegaKappa:  // r23 = −sin ω, r13 = −sin φ cos ω, r33 = cos φ cos ω
      a[1] = std::atan2(-R[5], std::hypot(R[3], R[4]));
      a[0] = std::atan2(-R[2], R[8]);
      a[2] = std::atan2(R[3], R[4]);  // r21 = cos ω sin κ, r22 = cos ω cos κ
      return;
    case RotationConvention::kKappaPhiOmega:  // r31 = −sin φ, r32 = cos φ sin ω, r33 = cos φ cos ω
      a[1] = std::atan2(-R[6], std::hypot(R[7], R[8]));
      a[2] = std::atan2(R[7], R[8]);
      a[0] = std::atan2(R[3], R[0]);  // r21 = sin κ cos φ, r11 = cos κ cos φ
      return;
    default:
      OmegaPhiKappaFromRotation(R, &a[0], &a[1], &a[2]);
  }
}

void QuaternionFromAngles(RotationConvention convention, const double* a, double* q) {
  double R[9];
  RotationFromAngles(convention, a, R);
  QuaternionFromRotation(R, q);
}

void AnglesFromQuaternion(RotationConvention convention, const double* q, double* a) {
  double R[9];
  RotationFromQuaternion(q, R);
  AnglesFromRotation(convention, R, a);
}

}  // namespace uniat::models
