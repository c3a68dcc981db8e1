// Constants in templated kernels that serve double, ceres::Jet and nested
// Jets (Jet<Jet<double, N>, N>, used for second derivatives): write
// Constant<T>(2.0), not T(2.0), which a nested Jet cannot be built from.

#ifndef UNIAT_MODELS_SCALAR_H_
#define UNIAT_MODELS_SCALAR_H_

#include <ceres/jet.h>

namespace uniat::models {

template <typename T>
struct ConstantMaker {
  static T Make(double v) { return T(v); }
};

template <typename T, int N>
struct ConstantMaker<ceres::Jet<T, N>> {
  static ceres::Jet<T, N> Make(double v) { return ceres::Jet<T, N>(ConstantMaker<T>::Make(v)); }
};

template <typename T>
inline T Constant(double v) {
  return ConstantMaker<T>::Make(v);
}

}  // namespace uniat::models

#endif  // UNIAT_MODELS_SCALAR_H_
