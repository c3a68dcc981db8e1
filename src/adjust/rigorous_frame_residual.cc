#include "adjust/rigorous_frame_residual.h"

#include <ceres/autodiff_cost_function.h>

#include "models/taking/frame_model.h"

namespace uniat::adjust {
namespace {

struct RigorousFrameFunctor {
  template <typename T>
  bool operator()(const T* x, const T* frame, T* r) const {
    T xp[2];
    if (!models::FrameKernel::Project(frame, x, xp)) return false;
    const T ex = T(xp_obs[0]) - xp[0], ey = T(xp_obs[1]) - xp[1];
    r[0] = sqrt_info(0, 0) * ex + sqrt_info(0, 1) * ey;
    r[1] = sqrt_info(1, 0) * ex + sqrt_info(1, 1) * ey;
    return true;
  }
  Eigen::Vector2d xp_obs;
  Eigen::Matrix2d sqrt_info;
};

}  // namespace

ceres::CostFunction* CreateRigorousFrameResidual(const Eigen::Vector2d& xp_obs,
                                                 const Eigen::Matrix2d& sqrt_info) {
  return new ceres::AutoDiffCostFunction<RigorousFrameFunctor, 2, 3,
                                         models::FrameKernel::kNumParams>(
      new RigorousFrameFunctor{xp_obs, sqrt_info});
}

}  // namespace uniat::adjust
