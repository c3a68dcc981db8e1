// The textbook reference residual of a frame image: collinearity
// (models/taking/frame_model.h) differentiated by Ceres autodiff,
//   r = S · (x'_obs − F(x)),
// blocks: x (3, m, cartesian) | frame parameters (10: X0 Y0 Z0 qw qx qy qz c xp_H yp_H).
// It is the baseline the universal residual is measured against.

#ifndef UNIAT_ADJUST_RIGOROUS_FRAME_RESIDUAL_H_
#define UNIAT_ADJUST_RIGOROUS_FRAME_RESIDUAL_H_

#include <Eigen/Core>
#include <ceres/cost_function.h>

namespace uniat::adjust {

// A new autodiff cost function (the caller or the ceres::Problem owns it).
ceres::CostFunction* CreateRigorousFrameResidual(const Eigen::Vector2d& xp_obs,
                                                 const Eigen::Matrix2d& sqrt_info);

}  // namespace uniat::adjust

#endif  // UNIAT_ADJUST_RIGOROUS_FRAME_RESIDUAL_H_
