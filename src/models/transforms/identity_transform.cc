#include "models/transforms/identity_transform.h"

namespace uniat::models {

bool IdentityTransform::Apply(const double*, const double*, const Eigen::Vector3d& Xbar,
                              Eigen::Vector3d* x) const {
  *x = Xbar;
  return true;
}

bool IdentityTransform::Evaluate(const double*, const double*, const Eigen::Vector3d& Xbar,
                                 Order order, TransformDerivatives* d) const {
  d->x = Xbar;
  if (order == Order::kValue) return true;
  d->U_X.setIdentity();
  d->U_p.resize(3, 0);
  d->U_eye.setZero();
  for (auto& h : d->U_XX) h.setZero();
  return true;
}

}  // namespace uniat::models
