// Identity U: x = X̄. The object system is already the cartesian system in
// which the taking model holds.

#ifndef UNIAT_MODELS_IDENTITY_TRANSFORM_H_
#define UNIAT_MODELS_IDENTITY_TRANSFORM_H_

#include <vector>

#include "models/model.h"

namespace uniat::models {

class IdentityTransform final : public ObjectTransform {
 public:
  std::string name() const override { return "identity"; }
  std::string description() const override { return "identity (object system is cartesian)"; }
  const std::vector<ParamInfo>& params_info() const override { return info_; }
  bool is_affine() const override { return true; }
  bool Apply(const double* params, const double* eye, const Eigen::Vector3d& Xbar,
             Eigen::Vector3d* x) const override;
  bool Evaluate(const double* params, const double* eye, const Eigen::Vector3d& Xbar, Order order,
                TransformDerivatives* d) const override;
  bool Inverse(const double* params, const double* eye, const Eigen::Vector3d& x,
               Eigen::Vector3d* Xbar) const override {
    *Xbar = x;
    return true;
  }

 private:
  std::vector<ParamInfo> info_;
};

}  // namespace uniat::models

#endif  // UNIAT_MODELS_IDENTITY_TRANSFORM_H_
