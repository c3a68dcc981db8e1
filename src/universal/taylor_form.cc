#include "universal/taylor_form.h"

namespace uniat::models {
namespace {

bool AllZero(const Eigen::Matrix3d& m) { return (m.array() == 0.0).all(); }

}  // namespace

bool TaylorSegment::Build(const ImageChain& chain, const Eigen::Vector3d& Xbar0,
                          TaylorSegment* segment) {
  IdealDerivatives d;
  if (!chain.EvaluateIdeal(Xbar0, Order::kSecond, &d)) return false;
  return FromDerivatives(chain, Xbar0, d, segment);
}

bool TaylorSegment::Reform(const ImageChain& chain, const TaylorSegment& previous,
                           TaylorSegment* segment) {
  if (!previous.has_U) return Build(chain, previous.Xbar0, segment);
  IdealDerivatives d;
  if (!chain.EvaluateIdealThroughU(previous.x0, previous.U_X, previous.U_XX, &d)) return false;
  return FromDerivatives(chain, previous.Xbar0, d, segment);
}

bool TaylorSegment::FromDerivatives(const ImageChain& chain, const Eigen::Vector3d& Xbar0,
                                    const IdealDerivatives& d, TaylorSegment* segment) {
  segment->valid = true;
  segment->Xbar0 = Xbar0;
  segment->xp0 = d.xp;
  segment->K = d.K;
  // Symmetrise: generated Hessians are symmetric to rounding only.
  for (int k = 0; k < 2; ++k) segment->R[k] = 0.5 * (d.R[k] + d.R[k].transpose());
  segment->has_R = !(AllZero(segment->R[0]) && AllZero(segment->R[1]));
  segment->has_ratio = d.has_ratio;
  if (d.has_ratio) {
    if (d.xi == 0.0) return false;
    segment->xi0 = d.xi;
    segment->xi_lin = d.xi_X;
    segment->xi_quad = 0.5 * (d.xi_XX + d.xi_XX.transpose());
    segment->has_xi_quad = !AllZero(segment->xi_quad);
  } else {
    segment->xi0 = 1.0;
    segment->xi_lin.setZero();
    segment->xi_quad.setZero();
    segment->has_xi_quad = false;
  }
  segment->exact = chain.IsAffineU() && !segment->has_R && !segment->has_xi_quad;
  segment->has_tau = d.has_tau;
  segment->tau0 = d.tau;
  segment->tau_X = d.tau_X;
  segment->tau_R = 0.5 * (d.tau_XX + d.tau_XX.transpose());
  if (d.has_tau && d.has_ratio) {
    const Eigen::Matrix3d sym = d.tau_X.transpose() * d.xi_X;
    segment->tau_R += (sym + sym.transpose()) / d.xi;
  }
  segment->has_U = !chain.U().empty();
  segment->x0 = d.x;
  segment->U_X = d.U_X;
  for (int m = 0; m < 3; ++m) segment->U_XX[m] = 0.5 * (d.U_XX[m] + d.U_XX[m].transpose());
  return true;
}

bool TaylorSegment::EvaluateWithJacobian(const Eigen::Vector3d& Xbar, Eigen::Vector2d* xp,
                                         Eigen::Matrix<double, 2, 3>* J) const {
  if (!valid) return false;
  const Eigen::Vector3d dX = Xbar - Xbar0;
  Eigen::Vector2d q = K * dX;
  Eigen::Matrix<double, 2, 3> q_X = K;  // ∂q/∂X̄
  if (has_R) {
    const Eigen::Vector3d R0dX = R[0] * dX, R1dX = R[1] * dX;
    q[0] += 0.5 * dX.dot(R0dX);
    q[1] += 0.5 * dX.dot(R1dX);
    q_X.row(0) += R0dX.transpose();
    q_X.row(1) += R1dX.transpose();
  }
  if (!has_ratio) {
    *xp = xp0 + q;
    *J = q_X;
    return true;
  }
  double dxi = xi_lin.dot(dX);
  Eigen::RowVector3d dxi_X = xi_lin;
  if (has_xi_quad) {
    const Eigen::Vector3d QdX = xi_quad * dX;
    dxi += 0.5 * dX.dot(QdX);
    dxi_X += QdX.transpose();
  }
  const double denominator = xi0 + dxi;
  if (!Admissible(denominator)) return false;
  const double s = xi0 / denominator;  // ξ0/(ξ0 + dξ)
  *xp = xp0 + s * q;
  // ∂(s q)/∂X̄ = s q_X − (s/(ξ0 + dξ)) q ⊗ ∂dξ/∂X̄
  *J = s * q_X - (s / denominator) * q * dxi_X;
  return true;
}

bool TaylorSegment::IdealParamJacobian(const ImageChain& chain, const Eigen::Vector3d& Xbar,
                                       bool u_fixed, ChainParamJacobian<2>* J_p) const {
  if (has_U && u_fixed) {
    Eigen::Vector2d unused;
    const Eigen::Vector3d x = ApproximateU(Xbar);
    return has_tau ? chain.EvaluateTakingAtTau(x, PredictTau(Xbar), &unused, J_p)
                   : chain.EvaluateTakingAt(x, &unused, J_p);
  }
  IdealDerivatives d;
  if (!(has_tau ? chain.EvaluateIdealAtTau(Xbar, PredictTau(Xbar), &d)
                : chain.EvaluateIdeal(Xbar, Order::kFirst, &d))) {
    return false;
  }
  *J_p = d.J_p;
  return true;
}

}  // namespace uniat::models
