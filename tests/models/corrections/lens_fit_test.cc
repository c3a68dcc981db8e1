// Fitting one lens model to another (lens_fit.h): forward Brown of a
// digital frame camera as backward Brown and back, against the mapping
// itself (the fitted model reproduces the source's observed points to the
// reported RMS) and the first-order relation k_backward ≈ −k_forward.

#include "models/corrections/lens_fit.h"

#include <cmath>

#include <gtest/gtest.h>

#include "models/corrections/brown_backward_correction.h"
#include "models/corrections/brown_correction.h"

namespace uniat::models {
namespace {

TEST(LensFit, ForwardBrownAsBackwardAndBack) {
  // 11000 × 7500 px, k1 = −3e-11 px⁻² (~8 px at the corner), as the
  // simulated aerial camera.
  const auto forward = MakeBrownCorrection();
  const auto backward = MakeBrownBackwardCorrection();
  const std::vector<double> f = {12.0, -8.0, -3e-11, 1.5e-19, 0.0, 2e-8, -1e-8};
  const Eigen::Vector4d box(-5500, -3750, 5500, 3750);
  std::vector<double> start = backward->DefaultParams();
  start[0] = 12.0;
  start[1] = -8.0;
  for (int q = 2; q < 7; ++q) start[q] = -f[q];
  const std::vector<int> free = {2, 3, 4, 5, 6, 7, 8};
  const LensFit b = FitCorrection(*forward, f, *backward, start, free, box);
  ASSERT_TRUE(b.ok);
  EXPECT_LT(b.rms, 0.01);  // px: the two polynomials differ at third order in k1
  EXPECT_NEAR(b.params[2], -f[2], 0.05 * std::abs(f[2]));
  EXPECT_EQ(b.params[0], 12.0);  // the centre is kept
  // The fitted model, point by point, against the source.
  double worst = 0.0;
  for (double x = -5500; x <= 5500; x += 1100) {
    for (double y = -3750; y <= 3750; y += 750) {
      Eigen::Vector2d a, c;
      ASSERT_TRUE(forward->Apply(f.data(), Eigen::Vector2d(x, y), &a));
      ASSERT_TRUE(backward->Apply(b.params.data(), Eigen::Vector2d(x, y), &c));
      worst = std::max(worst, (a - c).norm());
    }
  }
  EXPECT_LE(worst, b.max + 1e-9);
  // And back: the forward model fitted to the fitted backward one.
  std::vector<double> start_f = f;
  const LensFit back = FitCorrection(*backward, b.params, *forward, start_f, {2, 3, 4, 5, 6},
                                     box);
  ASSERT_TRUE(back.ok);
  EXPECT_LT(back.rms, 0.01);
  EXPECT_NEAR(back.params[2], f[2], 0.01 * std::abs(f[2]));
}

}  // namespace
}  // namespace uniat::models
