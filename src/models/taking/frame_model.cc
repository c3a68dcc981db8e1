#include "models/taking/frame_model.h"

#include <Eigen/Dense>

#include "models/generated_model.h"

namespace uniat::models {

std::vector<ParamInfo> FrameKernel::Params() {
  return {
      {"X0", "m", 0.0, true, "projection centre X"},
      {"Y0", "m", 0.0, true, "projection centre Y"},
      {"Z0", "m", 0.0, true, "projection centre Z"},
      {"qw", "1", 1.0, true, "quaternion of R_object_from_image, w"},
      {"qx", "1", 0.0, true, "quaternion of R_object_from_image, x"},
      {"qy", "1", 0.0, true, "quaternion of R_object_from_image, y"},
      {"qz", "1", 0.0, true, "quaternion of R_object_from_image, z"},
      {"c", "iu", 1.0, false, "principal distance (camera units)", ParamScope::kCamera},
      {"xp_H", "iu", 0.0, false, "principal point x'_H (camera units)", ParamScope::kCamera},
      {"yp_H", "iu", 0.0, false, "principal point y'_H (camera units)", ParamScope::kCamera},
  };
}

FrameModel::FrameModel() : info_(FrameKernel::Params()) {}

bool FrameModel::Project(const double* params, const Eigen::Vector3d& x,
                         Eigen::Vector2d* xp) const {
  return FrameKernel::Project(params, x.data(), xp->data());
}

bool FrameModel::ProjectionCentre(const double* params, Eigen::Vector3d* eye,
                                  ParamJacobian<3>* eye_p) const {
  *eye = Eigen::Vector3d(params[0], params[1], params[2]);
  if (eye_p != nullptr) {
    eye_p->setZero(3, FrameKernel::kNumParams);
    (*eye_p)(0, 0) = (*eye_p)(1, 1) = (*eye_p)(2, 2) = 1.0;
  }
  return true;
}

bool FrameModel::SetProjectionCentre(double* params, const Eigen::Vector3d& eye) const {
  for (int i = 0; i < 3; ++i) params[i] = eye[i];
  return true;
}

bool FrameModel::EvaluateAutodiff(const double* params, const Eigen::Vector3d& x, Order order,
                                  TakingDerivatives* d) const {
  return GeneratedTakingModel<FrameKernel>::EvaluateGenerated(params, x, order, d);
}

bool FrameModel::InFront(const double* params, const Eigen::Vector3d& x) const {
  double d[3];
  FrameKernel::ImageVector(params, x.data(), d);
  return d[2] < 0.0;
}

bool FrameModel::CheckParams(const double* p, std::string* error) const {
  if (!(p[FrameKernel::kC] > 0.0)) {
    *error = "principal distance c must be > 0, got " + std::to_string(p[FrameKernel::kC]);
    return false;
  }
  const double n2 = p[3] * p[3] + p[4] * p[4] + p[5] * p[5] + p[6] * p[6];
  if (!(n2 > 0.0)) {
    *error = "the rotation quaternion must not be zero";
    return false;
  }
  return true;
}

bool FrameModel::ProjectWithJacobians(const double* p, const double* x, double* xp, double* F_x,
                                      double* F_p) {
  using FK = FrameKernel;
  const double w = p[FK::kQw], qx = p[FK::kQx], qy = p[FK::kQy], qz = p[FK::kQz];
  const double n2 = w * w + qx * qx + qy * qy + qz * qz;
  double R[9];
  RotationFromQuaternion(p + FK::kQw, R);
  const Eigen::Vector3d Delta(x[0] - p[FK::kX0], x[1] - p[FK::kY0], x[2] - p[FK::kZ0]);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> Rm(R);
  const Eigen::Vector3d d = Rm.transpose() * Delta;
  const double xi = d[2];
  if (xi == 0.0) return false;
  const double c = p[FK::kC];
  const double inv_xi = 1.0 / xi;
  xp[0] = p[FK::kXpH] - c * d[0] * inv_xi;
  xp[1] = p[FK::kYpH] - c * d[1] * inv_xi;
  if (F_x == nullptr && F_p == nullptr) return true;

  // A = ∂x'/∂d.
  Eigen::Matrix<double, 2, 3> A;
  A << -c * inv_xi, 0.0, c * d[0] * inv_xi * inv_xi,  //
      0.0, -c * inv_xi, c * d[1] * inv_xi * inv_xi;
  const Eigen::Matrix<double, 2, 3> Fx = A * Rm.transpose();
  if (F_x != nullptr) {
    Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> F_x_map(F_x);
    F_x_map = Fx;
  }
  if (F_p == nullptr) return true;

  Eigen::Map<Eigen::Matrix<double, 2, FK::kNumParams, Eigen::RowMajor>> Fp(F_p);
  Fp.block<2, 3>(0, FK::kX0) = -Fx;
  // ∂d/∂q with d = h(q)/|q|², h(q) = (w² − |u|²)Δ + 2(u·Δ)u − 2w(u×Δ).
  const Eigen::Vector3d u(qx, qy, qz);
  Eigen::Matrix3d Delta_cross;
  Delta_cross << 0.0, -Delta[2], Delta[1], Delta[2], 0.0, -Delta[0], -Delta[1], Delta[0], 0.0;
  Eigen::Matrix<double, 3, 4> dh_dq;
  dh_dq.col(0) = 2.0 * w * Delta - 2.0 * u.cross(Delta);
  dh_dq.rightCols<3>() = -2.0 * Delta * u.transpose() +
                         2.0 * u.dot(Delta) * Eigen::Matrix3d::Identity() +
                         2.0 * u * Delta.transpose() + 2.0 * w * Delta_cross;
  // ∂d/∂q = (∂h/∂q − 2 d qᵀ)/|q|², and A·d = 0 (x' does not change when d
  // is scaled), so the second term drops out of ∂x'/∂q.
  Fp.block<2, 4>(0, FK::kQw) = (A * dh_dq) / n2;
  Fp(0, FK::kC) = -d[0] * inv_xi;
  Fp(1, FK::kC) = -d[1] * inv_xi;
  Fp(0, FK::kXpH) = 1.0;
  Fp(1, FK::kXpH) = 0.0;
  Fp(0, FK::kYpH) = 0.0;
  Fp(1, FK::kYpH) = 1.0;
  return true;
}

bool FrameModel::Evaluate(const double* params, const Eigen::Vector3d& x, Order order,
                          TakingDerivatives* d) const {
  if (order == Order::kValue) return Project(params, x, &d->xp);
  Eigen::Matrix<double, 2, 3, Eigen::RowMajor> F_x;
  d->F_p.resize(2, FrameKernel::kNumParams);
  if (!ProjectWithJacobians(params, x.data(), d->xp.data(), F_x.data(), d->F_p.data())) {
    return false;
  }
  d->F_x = F_x;
  d->has_ratio = true;
  if (order == Order::kFirst) return true;
  // ξ = (Rᵀ(x − X0))_3 is linear in x: ξ_x = third column of R as a row, ξ_xx = 0.
  double R[9];
  RotationFromQuaternion(params + FrameKernel::kQw, R);
  d->xi_x = Eigen::RowVector3d(R[2], R[5], R[8]);
  d->xi = d->xi_x.dot(x - Eigen::Vector3d(params[0], params[1], params[2]));
  d->xi_xx.setZero();
  // x' − x'_H = N(x)/ξ(x) with N linear, so F_xx[k] = −(F_x[k]ᵀξ_x + ξ_xᵀF_x[k])/ξ
  // and the ratio form's own second-order term R_F vanishes exactly.
  for (int k = 0; k < 2; ++k) {
    const Eigen::Matrix3d sym = d->F_x.row(k).transpose() * d->xi_x;
    d->F_xx[k] = -(sym + sym.transpose()) / d->xi;
    d->R_F[k].setZero();
  }
  return true;
}

}  // namespace uniat::models
