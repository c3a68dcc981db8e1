#include "models/transforms/cylinder_transform.h"

#include <cmath>
#include <sstream>

#include "models/generated_model.h"

namespace uniat::models {
namespace {

class CylinderTransform final : public GeneratedTransform<CylinderKernel> {
 public:
  bool CheckParams(const double* params, std::string* error) const override {
    if (!(params[CylinderKernel::kRho] > 0.0)) {
      std::ostringstream s;
      s.precision(10);
      s << "cylinder: radius rho must be > 0 (got " << params[CylinderKernel::kRho] << ")";
      *error = s.str();
      return false;
    }
    return true;
  }

  bool Inverse(const double* params, const double* /*eye*/, const Eigen::Vector3d& x,
               Eigen::Vector3d* Xbar) const override {
    return CylinderInverse(params, x, Xbar, nullptr);
  }
};

}  // namespace

std::vector<ParamInfo> CylinderKernel::Params() {
  return {
      {"Cx", "m", 0.0, false, "point on the cylinder axis, x"},
      {"Cy", "m", 0.0, false, "point on the cylinder axis, y"},
      {"Cz", "m", 0.0, false, "point on the cylinder axis, z"},
      {"rho", "m", 1.0, false, "cylinder radius (s is arc length on it)"},
      {"Omega", "rad", 0.0, false, "axis frame E = R(Omega, Phi, Kappa): rotation about x"},
      {"Phi", "rad", 0.0, false, "axis frame: rotation about y"},
      {"Kappa", "rad", 0.0, false, "axis frame: rotation about the axis (zero azimuth of s)"},
  };
}

bool CylinderInverse(const double* params, const Eigen::Vector3d& x, Eigen::Vector3d* Xbar,
                     std::string* error) {
  const double rho = params[CylinderKernel::kRho];
  if (!(rho > 0.0)) {
    if (error != nullptr) *error = "cylinder: radius rho must be > 0";
    return false;
  }
  double E[9];
  RotationFromOmegaPhiKappa(params[CylinderKernel::kOmega], params[CylinderKernel::kPhi],
                            params[CylinderKernel::kKappa], E);
  const Eigen::Vector3d dx = x - Eigen::Vector3d(params[0], params[1], params[2]);
  // v = Eᵀ(x − C): components along e1, e2, e3.
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) v[k] = E[k] * dx[0] + E[3 + k] * dx[1] + E[6 + k] * dx[2];
  const double rho_p = std::hypot(v[0], v[1]);
  if (!(rho_p > 1e-12 * v.norm())) {
    if (error != nullptr) *error = kCylinderOnAxisError;
    return false;
  }
  double angle = std::atan2(v[1], v[0]);  // [−π, π]; −π only for v2 = −0
  if (angle <= -M_PI) angle = M_PI;
  *Xbar = Eigen::Vector3d(rho * angle, v[2], rho_p - rho);
  return true;
}

std::unique_ptr<ObjectTransform> MakeCylinderTransform() {
  return std::make_unique<CylinderTransform>();
}

}  // namespace uniat::models
